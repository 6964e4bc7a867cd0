#include "toolkit/integrate/plan_rollout.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "plant/rotation.h"
#include "toolkit/common/error.h"

namespace landkit::integrate {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Vector12 SrbmRhs(const plant::SrbmParams& srbm, const Vector12& x, const Vector12& c,
                 const Vector12& f) {
  return plant::SrbmDynamics<double>(srbm, x, c, f);
}

}  // namespace

void PlanArrays::Validate() const {
  const int n = NumKnots();
  if (n < 2) throw common::ConfigError("plan: needs at least 2 knots, got " + std::to_string(n));
  if (x.cols() != n || c.cols() != n - 1 || f.cols() != n - 1) {
    throw common::ConfigError("plan: x must be 12 x N and c, f 12 x (N-1) with N = " +
                              std::to_string(n));
  }
  if (q.cols() != 0 && q.cols() != n - 1) {
    throw common::ConfigError("plan: q must be 12 x (N-1) or empty");
  }
  for (int k = 0; k + 1 < n; ++k) {
    if (!(t[k + 1] > t[k])) throw common::ConfigError("plan: knot times must increase");
  }
}

const char* InputHoldName(InputHold hold) { return common::EnumName(kInputHoldNames, hold); }

const char* RolloutModeName(RolloutMode mode) { return common::EnumName(kRolloutModeNames, mode); }

KnotError StateError(const Vector12& plan, const Vector12& truth) {
  KnotError e;
  e.position = (truth.segment<3>(0) - plan.segment<3>(0)).norm();
  const Eigen::Matrix3d r_plan = plant::RotationFromEulerZYX<double>(plan.segment<3>(3));
  const Eigen::Matrix3d r_true = plant::RotationFromEulerZYX<double>(truth.segment<3>(3));
  e.orientation = plant::RotationAngle(r_plan.transpose() * r_true);
  e.omega = (truth.segment<3>(6) - plan.segment<3>(6)).norm();
  e.velocity = (truth.segment<3>(9) - plan.segment<3>(9)).norm();
  if (!truth.allFinite()) {
    e.position = e.orientation = e.omega = e.velocity = kNaN;
  }
  return e;
}

void SrbmInputsAt(const PlanArrays& plan, InputHold hold, int k, double t, Vector12* c,
                  Vector12* f) {
  const int last = static_cast<int>(plan.c.cols()) - 1;
  if (hold == InputHold::kZeroOrder || k >= last) {
    *c = plan.c.col(k);
    *f = plan.f.col(k);
    return;
  }
  const double s = std::clamp((t - plan.t[k]) / (plan.t[k + 1] - plan.t[k]), 0.0, 1.0);
  *c = (1.0 - s) * plan.c.col(k) + s * plan.c.col(k + 1);
  *f = (1.0 - s) * plan.f.col(k) + s * plan.f.col(k + 1);
}

SrbmRolloutResult RolloutSrbm(const plant::SrbmParams& srbm, const PlanArrays& plan,
                              InputHold hold, RolloutMode mode, Integrator& integrator) {
  plan.Validate();
  if (integrator.StateSize() != 12) throw common::InternalError("RolloutSrbm", "integrator state size != 12");
  const int n = plan.NumKnots();
  SrbmRolloutResult out;
  out.x = Matrix12X::Constant(12, n, kNaN);
  out.x.col(0) = plan.x.col(0);
  out.error.assign(n, KnotError{});
  out.status = IntegrationStatus::kOk;

  const SegmentRhsFunction rhs = [&](int k, double t, const ConstVectorRef& x, VectorRef xdot) {
    Vector12 c, f;
    SrbmInputsAt(plan, hold, k, t, &c, &f);
    xdot = SrbmRhs(srbm, x, c, f);
  };

  if (mode == RolloutMode::kOpenLoop) {
    const IntegrationResult r =
        IntegrateSegments(integrator, rhs, plan.t, plan.x.col(0), 1);
    out.rhs_evals = r.stats.rhs_evals;
    for (size_t i = 0; i < r.x.size() && static_cast<int>(i) < n; ++i) out.x.col(i) = r.x[i];
    if (r.status != IntegrationStatus::kOk) {
      out.status = r.status;
      out.message = r.message;
    }
  } else {
    for (int k = 0; k + 1 < n; ++k) {
      const RhsFunction fk = [&, k](double t, const ConstVectorRef& x, VectorRef xdot) {
        rhs(k, t, x, xdot);
      };
      const Eigen::VectorXd x0 = plan.x.col(k);
      const IntegrationResult r = integrator.Integrate(fk, plan.t[k], x0, {plan.t[k + 1]});
      out.rhs_evals += r.stats.rhs_evals;
      if (r.status != IntegrationStatus::kOk) {
        out.status = r.status;
        out.message = "interval " + std::to_string(k) + ": " + r.message;
        break;
      }
      out.x.col(k + 1) = r.x.back();
    }
  }
  for (int k = 0; k < n; ++k) out.error[k] = StateError(plan.x.col(k), out.x.col(k));
  return out;
}

Matrix12X DiscretizeSrbm(const plant::SrbmParams& srbm, const PlanArrays& plan,
                         FixedStepMethod method, int substeps, IntegrationStatus* status) {
  plan.Validate();
  if (substeps < 1) throw common::InternalError("DiscretizeSrbm", "substeps must be >= 1");
  const int n = plan.NumKnots();
  Matrix12X x = Matrix12X::Constant(12, n, kNaN);
  x.col(0) = plan.x.col(0);
  if (status) *status = IntegrationStatus::kOk;
  for (int k = 0; k + 1 < n; ++k) {
    const Vector12 c = plan.c.col(k), f = plan.f.col(k);
    const RhsFunction fk = [&](double, const ConstVectorRef& s, VectorRef sdot) {
      sdot = SrbmRhs(srbm, s, c, f);
    };
    const Eigen::VectorXd x0 = x.col(k);
    const FixedStepResult r =
        IntegrateFixedStep(fk, method, plan.t[k], x0, plan.t[k + 1], substeps);
    if (r.status != IntegrationStatus::kOk) {
      if (status) *status = r.status;
      break;
    }
    x.col(k + 1) = r.x_final;
  }
  return x;
}

double LogLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int m = 0;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!(x[i] > 0) || !(y[i] > 0) || !std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
    ++m;
  }
  if (m < 2) return kNaN;
  const double den = m * sxx - sx * sx;
  return den == 0.0 ? kNaN : (m * sxy - sx * sy) / den;
}

ConvergenceResult ConvergenceStudy(const plant::SrbmParams& srbm, const PlanArrays& plan,
                                   FixedStepMethod method, const std::vector<int>& substeps,
                                   const Matrix12X& reference) {
  ConvergenceResult out;
  out.method = method;
  std::vector<double> hs, es;
  const int n = plan.NumKnots();
  for (const int m : substeps) {
    const Matrix12X x = DiscretizeSrbm(srbm, plan, method, m);
    ConvergencePoint p;
    p.substeps = m;
    p.h_scale = 1.0 / m;
    double worst = 0.0;
    for (int k = 0; k < n; ++k) {
      const double e = (x.col(k) - reference.col(k)).norm();
      worst = std::isfinite(e) ? std::max(worst, e) : kNaN;
      if (!std::isfinite(worst)) break;
    }
    p.max_error = worst;
    p.final_error = StateError(reference.col(n - 1), x.col(n - 1));
    out.points.push_back(p);
    hs.push_back(p.h_scale);
    es.push_back(p.max_error);
  }
  out.order = LogLogSlope(hs, es);
  return out;
}

// ---- Full plant ----

JointSpline::JointSpline(const PlanArrays& plan) {
  const int n = plan.NumKnots();
  if (plan.q.cols() != n - 1) throw common::InternalError("JointSpline", "plan has no joint angles");
  t_ = plan.t;
  q_.resize(n);
  for (int k = 0; k + 1 < n; ++k) q_[k] = plan.q.col(k);
  q_[n - 1] = q_[n - 2];
  slope_.assign(n, plant::JointVector::Zero());
  for (int k = 1; k + 1 < n; ++k) {
    slope_[k] = (q_[k + 1] - q_[k - 1]) / (t_[k + 1] - t_[k - 1]);
  }
}

int JointSpline::Segment(double t) const {
  const int n = static_cast<int>(t_.size());
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  const int k = static_cast<int>(it - t_.begin()) - 1;
  return std::clamp(k, 0, n - 2);
}

void JointSpline::Evaluate(double t, plant::JointVector* q, plant::JointVector* qd,
                           plant::JointVector* qdd) const {
  const int k = Segment(t);
  const double h = t_[k + 1] - t_[k];
  const double s = std::clamp((t - t_[k]) / h, 0.0, 1.0);
  // Cubic Hermite basis and its derivatives in s.
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s,
               d11 = 3 * s2 - 2 * s;
  const double e00 = 12 * s - 6, e10 = 6 * s - 4, e01 = -12 * s + 6, e11 = 6 * s - 2;
  const plant::JointVector& p0 = q_[k];
  const plant::JointVector& p1 = q_[k + 1];
  const plant::JointVector m0 = h * slope_[k], m1 = h * slope_[k + 1];
  *q = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1;
  *qd = (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / h;
  *qdd = (e00 * p0 + e10 * m0 + e01 * p1 + e11 * m1) / (h * h);
}

const char* ForcePointName(ForcePoint point) { return common::EnumName(kForcePointNames, point); }

Vector12 TrunkStateAsSrbm(const Eigen::VectorXd& s) {
  Vector12 x;
  const Eigen::Matrix3d r =
      Eigen::Quaterniond(s(3), s(4), s(5), s(6)).normalized().toRotationMatrix();
  x.segment<3>(0) = s.segment<3>(0);
  x.segment<3>(3) = plant::EulerZYXFromRotation(r);
  x.segment<3>(6) = s.segment<3>(10);
  x.segment<3>(9) = r * s.segment<3>(7);
  return x;
}

Eigen::VectorXd TrunkStateFromSrbm(const Vector12& x) {
  Eigen::VectorXd s(kFullPlantStateSize);
  const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(x.segment<3>(3));
  const Eigen::Quaterniond q(r);
  s.segment<3>(0) = x.segment<3>(0);
  s(3) = q.w(), s(4) = q.x(), s(5) = q.y(), s(6) = q.z();
  s.segment<3>(7) = r.transpose() * x.segment<3>(9);
  s.segment<3>(10) = x.segment<3>(6);
  return s;
}

namespace {

// Fills a MultibodyState from the 13-entry base state and the joint motion at t.
void MakeMultibodyState(const JointSpline* spline, const FullPlantOptions& opt, double t,
                        const ConstVectorRef& s, plant::MultibodyState* st,
                        plant::JointVector* qdd) {
  plant::JointVector qd;
  st->p_W = s.segment<3>(0);
  st->quat_WB = Eigen::Quaterniond(s(3), s(4), s(5), s(6));
  if (opt.lock_joints) {
    st->q = opt.locked_q;
    qd.setZero();
    qdd->setZero();
  } else {
    spline->Evaluate(t, &st->q, &qd, qdd);
  }
  st->v.segment<3>(0) = s.segment<3>(7);
  st->v.segment<3>(3) = s.segment<3>(10);
  st->v.tail<plant::kNumJoints>() = qd;
}

}  // namespace

FullPlantRolloutResult RolloutFullPlant(const plant::RobotModel& model, const PlanArrays& plan,
                                        Integrator& integrator, const FullPlantOptions& opt) {
  plan.Validate();
  if (integrator.StateSize() != kFullPlantStateSize) {
    throw common::InternalError("RolloutFullPlant", "integrator state size != 13");
  }
  const int n = plan.NumKnots();
  // Locked joints need no joint angles from the plan.
  std::optional<JointSpline> spline_storage;
  if (!opt.lock_joints) spline_storage.emplace(plan);
  const JointSpline* spline = spline_storage ? &*spline_storage : nullptr;
  plant::RobotData data(model);
  plant::MultibodyState st;

  const SegmentRhsFunction rhs = [&](int k, double t, const ConstVectorRef& s, VectorRef sdot) {
    plant::JointVector qdd;
    MakeMultibodyState(spline, opt, t, s, &st, &qdd);
    plant::ForwardKinematics(model, data, st);
    const plant::MassMatrixType& m = plant::MassMatrix(model, data);
    const plant::VelocityVector& b = plant::BiasForces(model, data);
    Eigen::Matrix<double, 6, 1> rhs_b = -m.block<6, plant::kNumJoints>(0, 6) * qdd - b.head<6>();
    const Eigen::Matrix3d r = data.r_world[0];
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const Eigen::Vector3d f = plan.f.col(k).segment<3>(3 * leg);
      if (opt.force_point == ForcePoint::kModelFeet) {
        const plant::ContactJacobianType j = plant::ContactJacobian(
            model, data, plant::ContactIndex(leg, plant::ContactKind::kFoot));
        rhs_b += j.leftCols<6>().transpose() * f;
      } else {
        // Force on the trunk in B and its moment about the trunk origin in B.
        const Eigen::Vector3d arm = plan.c.col(k).segment<3>(3 * leg) - st.p_W;
        rhs_b.head<3>() += r.transpose() * f;
        rhs_b.tail<3>() += r.transpose() * arm.cross(f);
      }
    }
    const Eigen::Matrix<double, 6, 1> a = m.topLeftCorner<6, 6>().llt().solve(rhs_b);
    const Eigen::Quaterniond quat = st.quat_WB.normalized();
    const Eigen::Vector3d w = s.segment<3>(10);
    const Eigen::Quaterniond qdot = quat * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z());
    sdot.segment<3>(0) = quat.toRotationMatrix() * s.segment<3>(7);
    sdot(3) = 0.5 * qdot.w();
    sdot(4) = 0.5 * qdot.x();
    sdot(5) = 0.5 * qdot.y();
    sdot(6) = 0.5 * qdot.z();
    sdot.segment<3>(7) = a.head<3>();
    sdot.segment<3>(10) = a.tail<3>();
  };

  std::vector<Event> events;
  for (int leg = 0; opt.detect_events && leg < plant::kNumLegs; ++leg) {
    Event e;
    e.name = "foot_" + std::to_string(leg);
    e.terminal = false;
    e.direction = EventDirection::kBoth;
    e.g = [&, leg](double t, const ConstVectorRef& s) {
      plant::JointVector qdd;
      MakeMultibodyState(spline, opt, t, s, &st, &qdd);
      plant::ForwardKinematics(model, data, st);
      return plant::ContactPosition(data, plant::ContactIndex(leg, plant::ContactKind::kFoot)).z();
    };
    events.push_back(std::move(e));
  }

  FullPlantRolloutResult out;
  out.status = IntegrationStatus::kOk;
  out.x = Matrix12X::Constant(12, n, kNaN);
  std::vector<RootHit> roots;
  if (opt.mode == RolloutMode::kOpenLoop) {
    const IntegrationResult r =
        IntegrateSegments(integrator, rhs, plan.t, TrunkStateFromSrbm(plan.x.col(0)), 1, events);
    out.status = r.status;
    out.message = r.message;
    out.rhs_evals = r.stats.rhs_evals;
    for (size_t i = 0; i < r.x.size() && static_cast<int>(i) < n; ++i) {
      out.x.col(i) = TrunkStateAsSrbm(r.x[i]);
    }
    roots = r.roots;
  } else {
    out.x.col(0) = plan.x.col(0);
    for (int k = 0; k + 1 < n; ++k) {
      const RhsFunction fk = [&, k](double t, const ConstVectorRef& s, VectorRef sdot) {
        rhs(k, t, s, sdot);
      };
      const IntegrationResult r = integrator.Integrate(
          fk, plan.t[k], TrunkStateFromSrbm(plan.x.col(k)), {plan.t[k + 1]}, events);
      out.rhs_evals += r.stats.rhs_evals;
      roots.insert(roots.end(), r.roots.begin(), r.roots.end());
      if (r.status != IntegrationStatus::kOk) {
        out.status = r.status;
        out.message = "interval " + std::to_string(k) + ": " + r.message;
        break;
      }
      out.x.col(k + 1) = TrunkStateAsSrbm(r.x.back());
    }
  }
  out.error.resize(n);
  for (int k = 0; k < n; ++k) out.error[k] = StateError(plan.x.col(k), out.x.col(k));
  for (const RootHit& h : roots) out.events.push_back({h.t, h.event, h.direction});
  return out;
}

}  // namespace landkit::integrate
