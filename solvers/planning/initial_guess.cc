#include "solvers/planning/initial_guess.h"

#include <algorithm>
#include <cmath>

#include "plant/leg_kinematics.h"
#include "plant/rotation.h"

namespace landkit::solvers {

namespace {

using Vec12 = Eigen::Matrix<double, 12, 1>;

Eigen::Vector3d HipWorld(const plant::SrbmParams& srbm, const Vec12& x, int leg) {
  const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(x.segment<3>(3));
  return x.head<3>() + r * srbm.hip_in_body[leg];
}

}  // namespace

LandingPlan MakePhysicalGuess(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                              const LandingNlpOptions& options, const FallCondition& condition) {
  options.Validate();
  ValidateCondition(condition);
  const InitialState init = MakeInitialState(srbm, options, condition);
  const int nk = options.NumKnots(), ni = nk - 1;
  const bool trap_p = options.transcription != Transcription::kForwardEuler;
  const double g = srbm.gravity, m = srbm.mass;
  const Eigen::Vector3d g_W(0, 0, -g);

  LandingPlan p;
  p.t.assign(nk, 0.0);
  for (int k = 1; k < nk; ++k) p.t[k] = p.t[k - 1] + options.dt[k - 1];
  p.x = Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, nk);
  p.c = Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, ni);
  p.f = Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, ni);
  p.q = Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, ni);
  p.tau = Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, ni);
  p.x.col(0) = init.x0;

  // 1. Ballistic flight with the NLP's discrete dynamics (zero force) to the expected touchdown.
  auto min_hip_height = [&](const Vec12& x) {
    double h = 1e9;
    for (int l = 0; l < 4; ++l) h = std::min(h, HipWorld(srbm, x, l).z());
    return h;
  };
  const double kTouch = 1e-9;
  int k_td = ni - 1;
  for (int k = 0; k < ni - 1; ++k) {
    const Vec12 xk = p.x.col(k);
    const double dt = options.dt[k];
    Vec12 xn = xk;
    const Eigen::Vector3d w = xk.segment<3>(6);
    xn.segment<3>(9) = xk.segment<3>(9) + dt * g_W;
    xn.segment<3>(6) = w - dt * srbm.inertia_B_inv * w.cross(srbm.inertia_B * w);
    xn.segment<3>(3) =
        xk.segment<3>(3) + dt * plant::EulerRateFromBodyRate<double>(xk.segment<3>(3)) * w;
    const Eigen::Vector3d v_mean =
        trap_p ? Eigen::Vector3d(0.5 * (xk.segment<3>(9) + xn.segment<3>(9)))
               : Eigen::Vector3d(xk.segment<3>(9));
    xn.head<3>() = xk.head<3>() + dt * v_mean;
    p.x.col(k + 1) = xn;
    if (min_hip_height(xn) <= options.l_td + kTouch) {
      k_td = k + 1;
      break;
    }
  }

  // 2. Stance: velocity decays linearly to zero over the stopping time, then z eases to z_ref.
  const double t_td = p.t[k_td], t_end = p.t[nk - 1];
  const Vec12 x_td = p.x.col(k_td);
  const Eigen::Vector3d v_td = x_td.segment<3>(9);
  const double stroke = std::max(x_td(2) - options.z_ref, 0.15);
  const double t_rem = t_end - t_td;
  double t_stop = v_td.z() < -1e-6 ? 2.0 * stroke / std::abs(v_td.z()) : 0.0;
  t_stop = std::min(t_stop, 0.8 * t_rem);
  for (int k = k_td; k < nk; ++k) {
    const double tau = p.t[k] - t_td;
    const double frac = t_stop > 0 ? std::max(0.0, 1.0 - tau / t_stop) : 0.0;
    p.x.block<3, 1>(9, k) = frac * v_td;
  }
  auto integrate_positions = [&]() {
    for (int k = k_td; k < ni; ++k) {
      const double dt = options.dt[k];
      const Eigen::Vector3d v0 = p.x.block<3, 1>(9, k), v1 = p.x.block<3, 1>(9, k + 1);
      const Eigen::Vector3d v_mean = trap_p ? Eigen::Vector3d(0.5 * (v0 + v1)) : v0;
      p.x.block<3, 1>(0, k + 1) = p.x.block<3, 1>(0, k) + dt * v_mean;
    }
  };
  integrate_positions();
  int k_stop = k_td;
  while (k_stop < nk - 1 && p.t[k_stop] - t_td < t_stop - 1e-12) ++k_stop;
  if (k_stop < nk - 2) {
    const double dz = options.z_ref - p.x(2, k_stop);
    const double t0 = p.t[k_stop], span = t_end - t0;
    std::vector<double> bump(nk, 0.0);
    for (int k = k_stop; k < nk; ++k) bump[k] = std::sin(M_PI * (p.t[k] - t0) / span);
    bump[nk - 1] = 0.0;
    double denom = 0.0;
    for (int k = k_stop; k < ni; ++k)
      denom += options.dt[k] * (trap_p ? 0.5 * (bump[k] + bump[k + 1]) : bump[k]);
    if (denom > 1e-12)
      for (int k = k_stop; k < nk; ++k) p.x(11, k) = dz * bump[k] / denom;
    integrate_positions();
  }

  // 3. Attitude linear to level (yaw kept) from touchdown to the end; omega from the discrete
  //    forward-Euler Euler-angle update.
  const Eigen::Vector3d rpy_td = x_td.segment<3>(3);
  const Eigen::Vector3d rpy_end(0.0, 0.0, rpy_td.z());
  for (int k = k_td; k < nk; ++k) {
    const double s = t_rem > 0 ? (p.t[k] - t_td) / t_rem : 1.0;
    p.x.block<3, 1>(3, k) = rpy_td + s * (rpy_end - rpy_td);
  }
  for (int k = k_td; k < ni; ++k) {
    const Eigen::Vector3d rate = (p.x.block<3, 1>(3, k + 1) - p.x.block<3, 1>(3, k)) / options.dt[k];
    const Eigen::Matrix3d tm = plant::EulerRateFromBodyRate<double>(p.x.block<3, 1>(3, k));
    p.x.block<3, 1>(6, k) = tm.partialPivLu().solve(rate);
  }
  p.x.block<3, 1>(6, nk - 1).setZero();

  // 4. Feet and forces. A leg is in stance from the first knot >= k_td where its hip is within
  //    l_td of the ground (or from the last interval at the latest); its foot stays at that
  //    knot's hip ground projection. Swing feet hang l_td below the hip (z clamped at 0).
  std::array<int, 4> stance_from{};
  for (int l = 0; l < 4; ++l) {
    stance_from[l] = ni - 1;
    for (int k = k_td; k < ni; ++k) {
      if (HipWorld(srbm, p.x.col(k), l).z() <= options.l_td + kTouch) {
        stance_from[l] = k;
        break;
      }
    }
    Eigen::Vector3d foot_fixed = Eigen::Vector3d::Zero();
    for (int k = 0; k < ni; ++k) {
      const Eigen::Vector3d hip = HipWorld(srbm, p.x.col(k), l);
      if (k == 0) {
        p.c.block<3, 1>(3 * l, 0) = init.c0.segment<3>(3 * l);
      } else if (k < stance_from[l]) {
        p.c.block<3, 1>(3 * l, k) =
            Eigen::Vector3d(hip.x(), hip.y(), std::max(0.0, hip.z() - options.l_td));
      } else {
        if (k == stance_from[l]) foot_fixed = Eigen::Vector3d(hip.x(), hip.y(), 0.0);
        p.c.block<3, 1>(3 * l, k) = foot_fixed;
      }
    }
  }
  for (int k = k_td; k < ni; ++k) {
    const Eigen::Vector3d total =
        m * ((p.x.block<3, 1>(9, k + 1) - p.x.block<3, 1>(9, k)) / options.dt[k] - g_W);
    int n_st = 0;
    for (int l = 0; l < 4; ++l) n_st += k >= stance_from[l] ? 1 : 0;
    if (n_st == 0) continue;
    Eigen::Vector3d per = total / n_st;
    per.z() = std::max(0.0, per.z());
    for (int l = 0; l < 4; ++l)
      if (k >= stance_from[l]) p.f.block<3, 1>(3 * l, k) = per;
  }

  // 5. Joint angles.
  for (int k = 0; k < ni; ++k)
    for (int l = 0; l < 4; ++l) p.q.block<3, 1>(3 * l, k) = options.crouch_q;
  if (options.guess_joint_angles == GuessJointAngles::kInverseKinematics) {
    FillJointAnglesByIk(model, p);
  } else {
    ComputeJointTorques(model, p);
  }
  if (!options.kinematics) {
    p.q.setZero();
    p.tau.setZero();
  }
  return p;
}

int FillJointAnglesByIk(const plant::RobotModel& model, LandingPlan& plan) {
  int out_of_reach = 0;
  const int ni = static_cast<int>(plan.c.cols());
  plan.q.setZero(12, ni);
  for (int k = 0; k < ni; ++k) {
    const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(plan.x.block<3, 1>(3, k));
    const Eigen::Vector3d p = plan.x.block<3, 1>(0, k);
    for (int l = 0; l < 4; ++l) {
      const Eigen::Vector3d p_B = r.transpose() * (plan.c.block<3, 1>(3 * l, k) - p);
      const plant::IkResult ik = plant::FootInverseKinematics(model.legs, l, p_B);
      if (ik.status != plant::IkStatus::kOk) ++out_of_reach;
      for (int j = 0; j < 3; ++j)
        plan.q(3 * l + j, k) = std::clamp(ik.q(j), model.nlp_q_min[j], model.nlp_q_max[j]);
    }
  }
  ComputeJointTorques(model, plan);
  return out_of_reach;
}

void ComputeJointTorques(const plant::RobotModel& model, LandingPlan& plan) {
  const int ni = static_cast<int>(plan.f.cols());
  plan.tau.setZero(12, ni);
  for (int k = 0; k < ni; ++k) {
    const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(plan.x.block<3, 1>(3, k));
    for (int l = 0; l < 4; ++l) {
      const Eigen::Vector3d q = plan.q.block<3, 1>(3 * l, k);
      const Eigen::Matrix3d j = plant::FootJacobianInBody<double>(model.legs, l, q);
      plan.tau.block<3, 1>(3 * l, k) = j.transpose() * (-(r.transpose() * plan.f.block<3, 1>(3 * l, k)));
    }
  }
}

}  // namespace landkit::solvers
