// Plan checker: every family re-evaluated in plain double from the plan's physical quantities,
// deliberately sharing no code with the NLP's element kernels (it uses plant/srbm.h's continuous
// dynamics and plant/leg_kinematics.h directly).
#include "solvers/planning/plan_checker.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "plant/leg_kinematics.h"
#include "plant/rotation.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {

namespace {

using Vec12 = Eigen::Matrix<double, 12, 1>;

Vec12 Rate(const plant::SrbmParams& srbm, const Vec12& x, const Vec12& c, const Vec12& f) {
  return plant::SrbmDynamics<double>(srbm, x, c, f);
}

Vec12 Rk4(const plant::SrbmParams& srbm, Vec12 x, const Vec12& c, const Vec12& f, double dt,
          int steps) {
  const double h = dt / steps;
  for (int s = 0; s < steps; ++s) {
    const Vec12 k1 = Rate(srbm, x, c, f);
    const Vec12 k2 = Rate(srbm, x + 0.5 * h * k1, c, f);
    const Vec12 k3 = Rate(srbm, x + 0.5 * h * k2, c, f);
    const Vec12 k4 = Rate(srbm, x + h * k3, c, f);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

double OrientationError(const Vec12& a, const Vec12& b) {
  const Eigen::Matrix3d ra = plant::RotationFromEulerZYX<double>(a.segment<3>(3));
  const Eigen::Matrix3d rb = plant::RotationFromEulerZYX<double>(b.segment<3>(3));
  return plant::RotationAngle(ra.transpose() * rb);
}

struct Tracker {
  FamilyViolation* fam;
  void Add(double violation, int knot, int leg = -1) {
    if (!(violation <= fam->max_violation)) {  // also catches NaN
      fam->max_violation = std::isnan(violation) ? INFINITY : violation;
      fam->worst_knot = knot;
      fam->worst_leg = leg;
    }
  }
  // Violation of lo <= v <= hi.
  void Range(double v, double lo, double hi, int knot, int leg = -1) {
    Add(std::max({lo - v, v - hi, 0.0}), knot, leg);
    if (std::isnan(v)) Add(NAN, knot, leg);
  }
};

}  // namespace

PlanCheck CheckPlan(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                    const LandingNlpOptions& options, const FallCondition& condition,
                    const LandingPlan& plan, const PlanCheckOptions& co) {
  const int nk = options.NumKnots(), ni = nk - 1;
  if (plan.x.cols() != nk || plan.c.cols() != ni || plan.f.cols() != ni ||
      (options.kinematics && plan.q.cols() != ni))
    throw common::InternalError("CheckPlan", "plan sizes do not match the options' time grid");
  PlanCheck out;
  out.families.resize(kNumFamilies);
  for (int i = 0; i < kNumFamilies; ++i) out.families[i].name = NlpFamilyName(i);
  auto T = [&](int fam) { return Tracker{&out.families[fam]}; };
  const InitialState init = MakeInitialState(srbm, options, condition);
  const double a_fr = options.pyramid_factor * options.mu;

  // Initial conditions.
  {
    Tracker t = T(kFamInitial);
    for (int i = 0; i < 12; ++i) t.Add(std::abs(plan.x(i, 0) - init.x0(i)), 0);
    if (options.free_initial_feet && options.kinematics) {  // c_0 free, not below the lowest
      const double lowest = LowestInitialFoot(init);
      for (int l = 0; l < 4; ++l) t.Add(std::max(0.0, lowest - plan.c(3 * l + 2, 0)), 0, l);
    } else {
      for (int i = 0; i < 12; ++i) t.Add(std::abs(plan.c(i, 0) - init.c0(i)), 0, i / 3);
    }
  }
  // Dynamics defects of the selected transcription.
  {
    Tracker t = T(kFamDynamics);
    const bool trap_p = options.transcription != Transcription::kForwardEuler;
    const bool trap_w = options.transcription == Transcription::kTrapezoidalFull;
    for (int k = 0; k < ni; ++k) {
      const double dt = options.dt[k];
      const Vec12 x0 = plan.x.col(k), x1 = plan.x.col(k + 1);
      const Vec12 c = plan.c.col(k), f = plan.f.col(k);
      const Vec12 r0 = Rate(srbm, x0, c, f), r1 = Rate(srbm, x1, c, f);
      for (int i = 0; i < 12; ++i) {
        const bool trap = (i < 6 && trap_p) || (i >= 6 && i < 9 && trap_w);
        const double rate = trap ? 0.5 * (r0(i) + r1(i)) : r0(i);
        t.Add(std::abs(x1(i) - x0(i) - dt * rate), k);
      }
    }
  }
  // Contact families.
  {
    Tracker tc = T(kFamComplementarity), tn = T(kFamNoSlip), tf = T(kFamFriction),
            tb = T(kFamContactBounds);
    for (int k = 0; k < ni; ++k) {
      for (int l = 0; l < 4; ++l) {
        const Eigen::Vector3d c = plan.c.block<3, 1>(3 * l, k), f = plan.f.block<3, 1>(3 * l, k);
        tb.Add(std::max(0.0, -c.z()), k, l);
        tb.Add(std::max(0.0, -f.z()), k, l);
        tc.Add(std::max(0.0, f.z() * c.z() - options.complementarity_eps), k, l);
        if (k + 1 < ni) {
          const Eigen::Vector3d d = plan.c.block<3, 1>(3 * l, k + 1) - c;
          for (int a = 0; a < 3; ++a)
            tn.Add(std::max(0.0, std::abs(f.z() * d(a)) - options.no_slip_eps), k, l);
        }
        tf.Add(std::max(0.0, std::abs(f.x()) - a_fr * f.z()), k, l);
        tf.Add(std::max(0.0, std::abs(f.y()) - a_fr * f.z()), k, l);
      }
    }
  }
  // Kinematic box and leg length (k >= 1; k = 0 is fixed by construction), FK, torque, joints.
  {
    Tracker tb = T(kFamKinematicBox), tl = T(kFamLegLength), tk = T(kFamFootFk),
            tt = T(kFamTorque), tj = T(kFamJointLimits);
    const BoxParams& box = options.box;
    const Eigen::Vector2d b = init.box_widening;
    for (int k = 0; k < ni; ++k) {
      const Eigen::Vector3d p = plan.x.block<3, 1>(0, k);
      const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(plan.x.block<3, 1>(3, k));
      for (int l = 0; l < 4; ++l) {
        const Eigen::Vector3d c = plan.c.block<3, 1>(3 * l, k);
        if (k >= 1) {
          const Eigen::Vector3d rel = c - (p + r * srbm.hip_in_body[l]);
          tb.Range(rel.x(), -(box.x_half + b.x()), box.x_half + b.x(), k, l);
          if (plant::SideSign(l) > 0) {
            tb.Range(rel.y(), -box.y_inboard, box.y_outboard + b.y(), k, l);
          } else {
            tb.Range(rel.y(), -(box.y_outboard + b.y()), box.y_inboard, k, l);
          }
          tb.Range(rel.z(), box.z_min, box.z_max, k, l);
          tl.Add(std::max(0.0, rel.norm() - options.l_max), k, l);
        }
        if (!options.kinematics) continue;
        const Eigen::Vector3d q = plan.q.block<3, 1>(3 * l, k);
        const Eigen::Vector3d foot = p + r * plant::FootPositionInBody<double>(model.legs, l, q);
        for (int a = 0; a < 3; ++a)
          tk.Add(std::max(0.0, std::abs(c(a) - foot(a)) - options.fk_tolerance), k, l);
        const Eigen::Matrix3d jac = plant::FootJacobianInBody<double>(model.legs, l, q);
        const Eigen::Vector3d tau = jac.transpose() * (-(r.transpose() * plan.f.block<3, 1>(3 * l, k)));
        for (int j = 0; j < 3; ++j) {
          const double tmax = model.Joint(j).torque_limit;
          tt.Add(std::max(0.0, std::abs(tau(j)) - tmax), k, l);
          tj.Range(q(j), model.nlp_q_min[j], model.nlp_q_max[j], k, l);
        }
      }
    }
  }
  // State and terminal bounds.
  {
    Tracker ts = T(kFamStateBounds), tt = T(kFamTerminal);
    for (int k = 1; k < nk; ++k) {
      ts.Range(plan.x(2, k), options.z_min, INFINITY, k);
      ts.Range(plan.x(4, k), -options.pitch_max, options.pitch_max, k);
    }
    const int kl = nk - 1;
    const double trp = options.terminal_roll_pitch_max, tw = options.terminal_omega_max;
    tt.Range(plan.x(2, kl), options.terminal_z_min, INFINITY, kl);
    tt.Range(plan.x(3, kl), -trp, trp, kl);
    tt.Range(plan.x(4, kl), -trp, trp, kl);
    for (int i = 0; i < 3; ++i) tt.Range(plan.x(6 + i, kl), -tw, tw, kl);
  }
  for (const FamilyViolation& f : out.families) out.max_violation = std::max(out.max_violation, f.max_violation);

  // Author's validity rules: knee / foot height, re-steps.
  out.min_foot_height = INFINITY;
  out.min_knee_height = INFINITY;
  for (int k = 0; k < ni; ++k) {
    const Eigen::Vector3d p = plan.x.block<3, 1>(0, k);
    const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(plan.x.block<3, 1>(3, k));
    for (int l = 0; l < 4; ++l) {
      Eigen::Vector3d q;
      if (options.kinematics) {
        q = plan.q.block<3, 1>(3 * l, k);
      } else {
        q = plant::FootInverseKinematics(model.legs, l, r.transpose() * (plan.c.block<3, 1>(3 * l, k) - p)).q;
      }
      const double foot_z =
          options.kinematics ? (p + r * plant::FootPositionInBody<double>(model.legs, l, q)).z()
                             : plan.c(3 * l + 2, k);
      const double knee_z = (p + r * plant::KneePositionInBody<double>(model.legs, l, q)).z();
      out.min_foot_height = std::min({out.min_foot_height, foot_z, plan.c(3 * l + 2, k)});
      out.min_knee_height = std::min(out.min_knee_height, knee_z);
    }
  }
  if (options.kinematics && options.knee_constraint) {
    Tracker t = T(kFamKneeHeight);
    for (int k = 0; k < ni; ++k) {
      const Eigen::Vector3d p = plan.x.block<3, 1>(0, k);
      const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(plan.x.block<3, 1>(3, k));
      for (int l = 0; l < 4; ++l) {
        const Eigen::Vector3d q = plan.q.block<3, 1>(3 * l, k);
        const double z = (p + r * plant::KneePositionInBody<double>(model.legs, l, q)).z();
        t.Add(std::max(0.0, options.knee_min_height - z), k, l);
      }
    }
    out.max_violation = std::max(out.max_violation, out.families[kFamKneeHeight].max_violation);
  }
  out.below_ground = !(out.min_foot_height >= co.ground_clearance) ||
                     !(out.min_knee_height >= co.ground_clearance);
  for (int l = 0; l < 4; ++l) {
    for (int k = 0; k < ni; ++k) {
      const double fz = plan.f(3 * l + 2, k);
      if (out.first_contact_knot[l] < 0) {
        if (fz >= co.restep_force) {
          out.first_contact_knot[l] = k;
          out.first_contact_time[l] = plan.t.size() > static_cast<size_t>(k) ? plan.t[k] : 0.0;
        }
      } else if (!(fz >= co.restep_force)) {
        out.restep = true;
      }
    }
  }
  for (int k = 0; k < ni; ++k) {
    double fz = 0.0;
    for (int l = 0; l < 4; ++l) fz += plan.f(3 * l + 2, k);
    out.peak_total_normal_force = std::max(out.peak_total_normal_force, fz);
  }
  for (int k = 0; k < nk; ++k) out.peak_omega = std::max(out.peak_omega, plan.x.block<3, 1>(6, k).norm());

  // Consistency against the continuous SRBM (fine RK4, inputs held per interval).
  const int steps = std::max(1, co.rk4_steps_per_interval);
  Vec12 open = plan.x.col(0);
  for (int k = 0; k < ni; ++k) {
    const Vec12 c = plan.c.col(k), f = plan.f.col(k);
    const Vec12 xe = Rk4(srbm, plan.x.col(k), c, f, options.dt[k], steps);
    const Vec12 xp = plan.x.col(k + 1);
    const double ep = (xe.head<3>() - xp.head<3>()).norm();
    const double eo = OrientationError(xp, xe);
    out.max_interval_position_error = std::max(out.max_interval_position_error, ep);
    if (!(eo <= out.max_interval_orientation_error)) {
      out.max_interval_orientation_error = eo;
      out.worst_orientation_interval = k;
    }
    open = Rk4(srbm, open, c, f, options.dt[k], steps);
  }
  out.open_loop_position_error = (open.head<3>() - plan.x.block<3, 1>(0, nk - 1)).norm();
  out.open_loop_orientation_error = OrientationError(plan.x.col(nk - 1), open);

  std::ostringstream msg;
  bool ok = true;
  for (const FamilyViolation& f : out.families) {
    if (!(f.max_violation <= co.tolerance)) {
      ok = false;
      msg << f.name << " violated by " << f.max_violation << " (knot " << f.worst_knot;
      if (f.worst_leg >= 0) msg << ", leg " << f.worst_leg;
      msg << "); ";
    }
  }
  if (out.below_ground) {
    ok = false;
    msg << "foot/knee below ground (foot " << out.min_foot_height << " m, knee "
        << out.min_knee_height << " m); ";
  }
  if (out.restep) {
    ok = false;
    msg << "re-step (f_z < " << co.restep_force << " N after first touchdown); ";
  }
  out.ok = ok;
  out.message = ok ? "ok" : msg.str();
  return out;
}

}  // namespace landkit::solvers
