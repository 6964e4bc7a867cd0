#include "toolkit/sim/ode_world.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <ode/ode.h>

#include "plant/actuator_model.h"
#include "plant/rotation.h"
#include "toolkit/common/error.h"

namespace landkit::sim {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

static_assert(sizeof(dReal) == sizeof(double), "landkit needs ODE built in double precision");

// ODE's library initialisation is process-global and reference-counted inside ODE
// (dInitODE2 / dCloseODE nest). Each world holds one guard, so the library lives exactly as
// long as some world does; the per-thread data is allocated for the constructing thread.
class OdeLibraryGuard {
 public:
  OdeLibraryGuard() {
    if (dInitODE2(0) == 0) throw common::InternalError("ODE", "dInitODE2 failed");
    dAllocateODEDataForThread(dAllocateMaskAll);
  }
  ~OdeLibraryGuard() { dCloseODE(); }
  OdeLibraryGuard(const OdeLibraryGuard&) = delete;
  OdeLibraryGuard& operator=(const OdeLibraryGuard&) = delete;
};

Matrix3d ToEigen(const dReal* r) {  // dMatrix3 is row-major with a row stride of 4
  Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r[4 * i + j];
  return m;
}

void ToOde(const Matrix3d& m, dMatrix3 r) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[4 * i + j] = m(i, j);
    r[4 * i + 3] = 0.0;
  }
}

Vector3d ToEigen3(const dReal* v) { return {v[0], v[1], v[2]}; }

// Contact geom classes, in the order their geoms are stored.
enum class GeomKind { kTrunk, kKnee, kFoot };

struct RobotGeom {
  dGeomID geom = nullptr;
  GeomKind kind = GeomKind::kTrunk;
  int leg = -1;
};

// Link poses and velocities for a given floating-base state and joint state.
struct LinkKinematics {
  std::array<Matrix3d, plant::kNumLinks> R_W;
  std::array<Vector3d, plant::kNumLinks> p_W;    // link frame origin
  std::array<Vector3d, plant::kNumLinks> omega_W;
  std::array<Vector3d, plant::kNumLinks> v_W;    // velocity of the link frame origin
};

// Forward kinematics of all link frames (URDF rule: child = parent * origin * Rot(axis, q)).
// Link i > 0 is moved by joint i - 1; parents precede children in the model's order.
LinkKinematics ComputeLinkKinematics(const plant::RobotModel& model, const Vector3d& p_W,
                                     const Matrix3d& R_WB, const Vector3d& v_W,
                                     const Vector3d& omega_W, const JointVector& q,
                                     const JointVector& qd) {
  LinkKinematics k;
  k.R_W[0] = R_WB;
  k.p_W[0] = p_W;
  k.v_W[0] = v_W;
  k.omega_W[0] = omega_W;
  for (int i = 1; i < plant::kNumLinks; ++i) {
    const plant::Link& link = model.links[i];
    const int p = link.parent;
    const Vector3d axis = link.joint_axis.normalized();
    const Matrix3d R_joint = Eigen::AngleAxisd(q(i - 1), axis).toRotationMatrix();
    k.R_W[i] = k.R_W[p] * link.joint_rotation * R_joint;
    k.p_W[i] = k.p_W[p] + k.R_W[p] * link.joint_origin;
    k.omega_W[i] = k.omega_W[p] + k.R_W[i] * axis * qd(i - 1);
    k.v_W[i] = k.v_W[p] + k.omega_W[p].cross(k.p_W[i] - k.p_W[p]);
  }
  return k;
}

int KneeLink(int leg) { return 1 + 3 * leg + 2; }

}  // namespace

void OdeWorldOptions::Validate() const {
  const std::string f = "OdeWorldOptions";
  auto positive = [&](double v, const char* key) {
    if (!std::isfinite(v) || v <= 0.0) throw common::ConfigError(f, key, "must be finite and > 0");
  };
  auto nonneg = [&](double v, const char* key) {
    if (!std::isfinite(v) || v < 0.0) throw common::ConfigError(f, key, "must be finite and >= 0");
  };
  positive(time_step, "time_step");
  if (time_step > 0.01) throw common::ConfigError(f, "time_step", "must be <= 0.01 s");
  nonneg(friction, "friction");
  positive(contact_erp, "contact_erp");
  if (contact_erp > 1.0) throw common::ConfigError(f, "contact_erp", "must be in (0, 1]");
  positive(contact_cfm, "contact_cfm");
  if (max_contacts_per_pair < 1 || max_contacts_per_pair > 16)
    throw common::ConfigError(f, "max_contacts_per_pair", "must be in 1..16");
  positive(stop_erp, "stop_erp");
  if (stop_erp > 1.0) throw common::ConfigError(f, "stop_erp", "must be in (0, 1]");
  nonneg(stop_cfm, "stop_cfm");
  positive(dry_friction_rate, "dry_friction_rate");
  nonneg(sensors.q_std, "sensors.q_std");
  nonneg(sensors.qd_std, "sensors.qd_std");
  nonneg(sensors.position_std, "sensors.position_std");
  nonneg(sensors.rpy_std, "sensors.rpy_std");
  nonneg(sensors.omega_std, "sensors.omega_std");
  nonneg(sensors.velocity_std, "sensors.velocity_std");
  if (!sensors.position_bias.allFinite() || !sensors.rpy_bias.allFinite() ||
      !sensors.omega_bias.allFinite() || !sensors.velocity_bias.allFinite())
    throw common::ConfigError(f, "sensors.*_bias", "must be finite");
}

struct OdeWorld::Impl {
  OdeLibraryGuard guard;  // first member: constructed first, destroyed last
  plant::RobotModel model;
  OdeWorldOptions options;

  dWorldID world = nullptr;
  dJointGroupID contact_group = nullptr;
  dGeomID ground = nullptr;
  std::array<dBodyID, plant::kNumLinks> bodies{};
  std::array<dJointID, kNumJoints> hinges{};
  std::array<dJointID, kNumJoints> rotor_rows{};
  std::vector<RobotGeom> geoms;
  std::vector<dContactGeom> contact_scratch;     // per geom pair
  std::vector<dJointFeedback> feedback;           // one per contact joint of the step
  std::vector<int> feedback_geom;                 // geom index of each contact joint

  double t = 0.0;
  WorldState state;
  ContactReport contacts;
  JointVector applied = JointVector::Zero();
  long non_finite_torque_steps = 0;
  std::mt19937_64 rng;

  Impl(const plant::RobotModel& m, const OdeWorldOptions& o) : model(m), options(o) {
    options.Validate();
    rng.seed(options.sensors.seed);
    Build();
  }

  ~Impl() {
    for (RobotGeom& g : geoms) dGeomDestroy(g.geom);
    if (ground) dGeomDestroy(ground);
    if (contact_group) dJointGroupDestroy(contact_group);
    if (world) dWorldDestroy(world);  // destroys bodies and non-group joints
  }

  void Build() {
    world = dWorldCreate();
    dWorldSetGravity(world, 0.0, 0.0, -model.gravity);
    // Joint rows: stiff (direct solver, double precision); drift corrected with ERP 0.2.
    dWorldSetERP(world, 0.2);
    dWorldSetCFM(world, 1e-9);
    dWorldSetAutoDisableFlag(world, 0);
    dWorldSetContactSurfaceLayer(world, 0.0);
    contact_group = dJointGroupCreate(0);

    // Bodies at q = 0, trunk 1 m up: the hinge zero angles are taken from this configuration.
    const JointVector zero = JointVector::Zero();
    const LinkKinematics k = ComputeLinkKinematics(model, Vector3d(0, 0, 1.0), Matrix3d::Identity(),
                                                   Vector3d::Zero(), Vector3d::Zero(), zero, zero);
    for (int i = 0; i < plant::kNumLinks; ++i) {
      const plant::LinkInertia& in = model.links[i].inertia;
      if (!(in.mass > 0.0))
        throw common::ConfigError(model.urdf_path, model.links[i].name + ".mass",
                                  "ODE needs a positive mass on every link");
      dBodyID b = dBodyCreate(world);
      dMass mass;
      dMassSetZero(&mass);
      const Matrix3d& I = in.inertia_com;
      dMassSetParameters(&mass, in.mass, 0.0, 0.0, 0.0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2),
                         I(1, 2));
      if (!dMassCheck(&mass))
        throw common::ConfigError(model.urdf_path, model.links[i].name + ".inertia",
                                  "not a physically valid inertia (ODE dMassCheck)");
      dBodySetMass(b, &mass);
      bodies[i] = b;
    }
    PlaceBodies(k);

    for (int j = 0; j < kNumJoints; ++j) {
      const int child = j + 1;
      const int parent = model.links[child].parent;
      const Vector3d axis_W = k.R_W[child] * model.links[child].joint_axis.normalized();
      const Vector3d anchor = k.p_W[child];
      dJointID h = dJointCreateHinge(world, nullptr);
      dJointAttach(h, bodies[child], bodies[parent]);
      dJointSetHingeAnchor(h, anchor.x(), anchor.y(), anchor.z());
      dJointSetHingeAxis(h, axis_W.x(), axis_W.y(), axis_W.z());
      const plant::JointTypeParams& jt = model.Joint(j);
      if (options.joint_stops) {
        // Set HiStop first then LoStop twice: ODE ignores a LoStop above the current HiStop.
        dJointSetHingeParam(h, dParamHiStop, jt.q_max);
        dJointSetHingeParam(h, dParamLoStop, jt.q_min);
        dJointSetHingeParam(h, dParamHiStop, jt.q_max);
        dJointSetHingeParam(h, dParamStopERP, options.stop_erp);
        dJointSetHingeParam(h, dParamStopCFM, options.stop_cfm);
        dJointSetHingeParam(h, dParamBounce, 0.0);
      }
      if (options.joint_friction && options.implicit_dry_friction && jt.dry_friction > 0.0) {
        dJointSetHingeParam(h, dParamVel, 0.0);
        dJointSetHingeParam(h, dParamFMax, jt.dry_friction);
        dJointSetHingeParam(h, dParamCFM, 1e-9);
      }
      hinges[j] = h;

      const double refl = jt.ReflectedInertia();
      if (options.rotor_inertia && refl > 0.0) {
        dJointID a = dJointCreateAMotor(world, nullptr);
        dJointAttach(a, bodies[child], bodies[parent]);
        dJointSetAMotorMode(a, dAMotorUser);
        dJointSetAMotorNumAxes(a, 1);
        dJointSetAMotorAxis(a, 0, 1, axis_W.x(), axis_W.y(), axis_W.z());
        dJointSetAMotorParam(a, dParamFMax, dInfinity);
        dJointSetAMotorParam(a, dParamVel, 0.0);
        // J v_new = v_target - CFM * lambda  =>  lambda = -(h / CFM) * qdd; CFM = h / I_refl.
        dJointSetAMotorParam(a, dParamCFM, options.time_step / refl);
        rotor_rows[j] = a;
      }
    }

    ground = dCreatePlane(nullptr, 0.0, 0.0, 1.0, 0.0);
    auto attach = [&](dGeomID g, int link, const Vector3d& p_link, GeomKind kind, int leg) {
      dGeomSetBody(g, bodies[link]);
      const Vector3d off = p_link - model.links[link].inertia.com;  // body origin = link COM
      dGeomSetOffsetPosition(g, off.x(), off.y(), off.z());
      geoms.push_back({g, kind, leg});
    };
    const Vector3d& box = model.contact.trunk_box;
    if (!(box.minCoeff() > 0.0))
      throw common::ConfigError(model.actuator_path, "contact.trunk_box", "must be > 0");
    if (!(model.contact.foot_radius > 0.0) || !(model.contact.knee_radius > 0.0))
      throw common::ConfigError(model.actuator_path, "contact.foot_radius/knee_radius",
                                "must be > 0");
    attach(dCreateBox(nullptr, box.x(), box.y(), box.z()), 0, Vector3d::Zero(), GeomKind::kTrunk,
           -1);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      // Knee sphere on the thigh, centred at the knee joint (robot_loader.h).
      attach(dCreateSphere(nullptr, model.contact.knee_radius), KneeLink(leg) - 1,
             model.legs.knee_in_hip[leg], GeomKind::kKnee, leg);
      attach(dCreateSphere(nullptr, model.contact.foot_radius), KneeLink(leg),
             model.legs.foot_in_knee[leg], GeomKind::kFoot, leg);
    }
    contact_scratch.resize(options.max_contacts_per_pair);
    feedback.resize(geoms.size() * options.max_contacts_per_pair);
    feedback_geom.resize(feedback.size());
  }

  void PlaceBodies(const LinkKinematics& k) {
    for (int i = 0; i < plant::kNumLinks; ++i) {
      const Vector3d c = k.R_W[i] * model.links[i].inertia.com;
      const Vector3d p = k.p_W[i] + c;
      const Vector3d v = k.v_W[i] + k.omega_W[i].cross(c);
      dMatrix3 r;
      ToOde(k.R_W[i], r);
      dBodySetPosition(bodies[i], p.x(), p.y(), p.z());
      dBodySetRotation(bodies[i], r);
      dBodySetLinearVel(bodies[i], v.x(), v.y(), v.z());
      dBodySetAngularVel(bodies[i], k.omega_W[i].x(), k.omega_W[i].y(), k.omega_W[i].z());
      dBodySetForce(bodies[i], 0.0, 0.0, 0.0);
      dBodySetTorque(bodies[i], 0.0, 0.0, 0.0);
    }
  }

  // Link frame origin of a body (the body origin sits at the link COM).
  Vector3d LinkOrigin(int i) const {
    const Matrix3d R = ToEigen(dBodyGetRotation(bodies[i]));
    return ToEigen3(dBodyGetPosition(bodies[i])) - R * model.links[i].inertia.com;
  }

  Vector3d PointOnLink(int i, const Vector3d& p_link) const {
    const Vector3d off = p_link - model.links[i].inertia.com;
    dVector3 out;
    dBodyGetRelPointPos(bodies[i], off.x(), off.y(), off.z(), out);
    return ToEigen3(out);
  }

  void UpdateState() {
    state.t = t;
    const Matrix3d R = ToEigen(dBodyGetRotation(bodies[0]));
    const Vector3d c = R * model.links[0].inertia.com;
    const Vector3d omega_W = ToEigen3(dBodyGetAngularVel(bodies[0]));
    state.body.R_WB = R;
    state.body.p_W = ToEigen3(dBodyGetPosition(bodies[0])) - c;
    state.body.v_W = ToEigen3(dBodyGetLinearVel(bodies[0])) - omega_W.cross(c);
    state.body.omega_B = R.transpose() * omega_W;
    state.body.rpy = plant::EulerZYXFromRotation(R);
    for (int j = 0; j < kNumJoints; ++j) {
      state.q(j) = dJointGetHingeAngle(hinges[j]);
      state.qd(j) = dJointGetHingeAngleRate(hinges[j]);
    }
    for (int leg = 0; leg < kNumLegs; ++leg) {
      state.p_W_knee[leg] = PointOnLink(KneeLink(leg), Vector3d::Zero());
      state.p_W_foot[leg] = PointOnLink(KneeLink(leg), model.legs.foot_in_knee[leg]);
    }
    const Vector3d half = 0.5 * model.contact.trunk_box;
    // Lowest corner: the box's support point along -z.
    const Vector3d down_B = R.transpose() * Vector3d(0, 0, -1);
    Vector3d corner;
    for (int a = 0; a < 3; ++a) corner(a) = down_B(a) >= 0.0 ? half(a) : -half(a);
    state.trunk_clearance = (state.body.p_W + R * corner).z();
  }

  bool StateFinite() const {
    constexpr double kMaxSpeed = 1e3;  // m/s or rad/s: far beyond anything physical here
    for (dBodyID b : bodies) {
      const Vector3d p = ToEigen3(dBodyGetPosition(b));
      const Vector3d v = ToEigen3(dBodyGetLinearVel(b));
      const Vector3d w = ToEigen3(dBodyGetAngularVel(b));
      if (!p.allFinite() || !v.allFinite() || !w.allFinite()) return false;
      if (v.norm() > kMaxSpeed || w.norm() > kMaxSpeed) return false;
    }
    return true;
  }

  void Reset(const InitialState& s) {
    if (!s.p_W.allFinite() || !s.rpy.allFinite() || !s.v_W.allFinite() ||
        !s.omega_B.allFinite() || !s.q.allFinite() || !s.qd.allFinite())
      throw common::ConfigError("InitialState", "*", "all values must be finite");
    const Matrix3d R = plant::RotationFromEulerZYX<double>(s.rpy);
    const LinkKinematics k =
        ComputeLinkKinematics(model, s.p_W, R, s.v_W, R * s.omega_B, s.q, s.qd);
    dJointGroupEmpty(contact_group);
    PlaceBodies(k);
    t = 0.0;
    applied.setZero();
    contacts = ContactReport{};
    non_finite_torque_steps = 0;
    rng.seed(options.sensors.seed);
    UpdateState();
  }

  StepStatus Step(const JointVector& tau_des) {
    const JointVector& qd = state.qd;
    if (!tau_des.allFinite()) ++non_finite_torque_steps;
    for (int j = 0; j < kNumJoints; ++j) {
      const plant::JointTypeParams& jt = model.Joint(j);
      const double tau_cmd = std::isfinite(tau_des(j)) ? tau_des(j) : 0.0;
      applied(j) = options.actuator_limits ? plant::ActuatorTorque(jt, model.motor, tau_cmd, qd(j))
                                           : tau_cmd;
      double tau = applied(j);
      if (options.joint_friction) {
        tau -= jt.damping * qd(j);
        if (!options.implicit_dry_friction)
          tau -= jt.dry_friction * std::clamp(qd(j) / options.dry_friction_rate, -1.0, 1.0);
      }
      dJointAddHingeTorque(hinges[j], tau);
      if (rotor_rows[j]) dJointSetAMotorParam(rotor_rows[j], dParamVel, qd(j));
    }

    dJointGroupEmpty(contact_group);
    int n_fb = 0;
    double max_depth = 0.0;
    for (int gi = 0; gi < static_cast<int>(geoms.size()); ++gi) {
      const int n = dCollide(geoms[gi].geom, ground, options.max_contacts_per_pair,
                             contact_scratch.data(), sizeof(dContactGeom));
      for (int c = 0; c < n; ++c) {
        dContact contact{};
        contact.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
        contact.surface.mu = options.friction;
        contact.surface.soft_erp = options.contact_erp;
        contact.surface.soft_cfm = options.contact_cfm;
        contact.surface.bounce = 0.0;
        contact.geom = contact_scratch[c];
        max_depth = std::max(max_depth, contact.geom.depth);
        dJointID cj = dJointCreateContact(world, contact_group, &contact);
        dJointAttach(cj, dGeomGetBody(geoms[gi].geom), nullptr);
        dJointSetFeedback(cj, &feedback[n_fb]);
        feedback_geom[n_fb] = gi;
        ++n_fb;
      }
    }

    dWorldStep(world, options.time_step);
    t += options.time_step;

    contacts = ContactReport{};
    for (int leg = 0; leg < kNumLegs; ++leg) contacts.foot_force_W[leg].setZero();
    contacts.num_contacts = n_fb;
    contacts.max_penetration = max_depth;
    for (int c = 0; c < n_fb; ++c) {
      const RobotGeom& g = geoms[feedback_geom[c]];
      switch (g.kind) {
        case GeomKind::kTrunk:
          contacts.trunk_contact = true;
          break;
        case GeomKind::kKnee:
          contacts.knee_contact[g.leg] = true;
          break;
        case GeomKind::kFoot:
          contacts.foot_contact[g.leg] = true;
          contacts.foot_force_W[g.leg] += ToEigen3(feedback[c].f1);
          break;
      }
    }

    if (!StateFinite()) {
      state.t = t;
      return StepStatus::kDiverged;
    }
    UpdateState();
    return StepStatus::kOk;
  }

  plant::ControllerInput Sense() {
    plant::ControllerInput in;
    in.t = t;
    in.q = state.q;
    in.qd = state.qd;
    in.body = state.body;
    const SensorNoiseOptions& s = options.sensors;
    std::normal_distribution<double> n01(0.0, 1.0);
    auto noise3 = [&](double sd) {
      return sd > 0.0 ? Vector3d(sd * n01(rng), sd * n01(rng), sd * n01(rng)) : Vector3d::Zero();
    };
    if (s.q_std > 0.0)
      for (int j = 0; j < kNumJoints; ++j) in.q(j) += s.q_std * n01(rng);
    if (s.qd_std > 0.0)
      for (int j = 0; j < kNumJoints; ++j) in.qd(j) += s.qd_std * n01(rng);
    in.body.p_W += s.position_bias + noise3(s.position_std);
    in.body.v_W += s.velocity_bias + noise3(s.velocity_std);
    in.body.omega_B += s.omega_bias + noise3(s.omega_std);
    const Vector3d drpy = s.rpy_bias + noise3(s.rpy_std);
    if (!drpy.isZero(0.0)) {
      in.body.rpy += drpy;
      in.body.R_WB = plant::RotationFromEulerZYX<double>(in.body.rpy);
    }
    return in;
  }

  double Energy() const {
    double e = 0.0;
    for (int i = 0; i < plant::kNumLinks; ++i) {
      const plant::LinkInertia& in = model.links[i].inertia;
      const Matrix3d R = ToEigen(dBodyGetRotation(bodies[i]));
      const Vector3d v = ToEigen3(dBodyGetLinearVel(bodies[i]));
      const Vector3d w = ToEigen3(dBodyGetAngularVel(bodies[i]));
      const Vector3d w_B = R.transpose() * w;
      e += 0.5 * in.mass * v.squaredNorm() + 0.5 * w_B.dot(in.inertia_com * w_B) +
           in.mass * model.gravity * dBodyGetPosition(bodies[i])[2];
    }
    return e;
  }
};

OdeWorld::OdeWorld(const plant::RobotModel& model, const OdeWorldOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {
  InitialState s;
  s.p_W = Vector3d(0.0, 0.0, 1.0);
  impl_->Reset(s);
}

OdeWorld::~OdeWorld() = default;

void OdeWorld::Reset(const InitialState& initial) { impl_->Reset(initial); }
StepStatus OdeWorld::Step(const JointVector& tau_desired) { return impl_->Step(tau_desired); }
double OdeWorld::Time() const { return impl_->t; }
double OdeWorld::TimeStep() const { return impl_->options.time_step; }
const WorldState& OdeWorld::State() const { return impl_->state; }
plant::ControllerInput OdeWorld::Sense() { return impl_->Sense(); }
const ContactReport& OdeWorld::Contacts() const { return impl_->contacts; }
const JointVector& OdeWorld::AppliedTorque() const { return impl_->applied; }
long OdeWorld::NonFiniteTorqueSteps() const { return impl_->non_finite_torque_steps; }
const plant::RobotModel& OdeWorld::Model() const { return impl_->model; }
const OdeWorldOptions& OdeWorld::Options() const { return impl_->options; }
double OdeWorld::MechanicalEnergy() const { return impl_->Energy(); }

}  // namespace landkit::sim
