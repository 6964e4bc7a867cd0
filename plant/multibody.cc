#include "plant/multibody.h"

#include <string>

#include "plant/rotation.h"
#include "toolkit/common/error.h"

namespace landkit::plant {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// (a . a) I - a a^T = [a]x^T [a]x, the parallel-axis term.
Matrix3d ParallelAxis(const Vector3d& a) {
  return a.squaredNorm() * Matrix3d::Identity() - a * a.transpose();
}

// Motion vector m (parent coordinates, at the parent origin) expressed at the origin of a child
// frame with axes r and origin p (both in parent coordinates), in child coordinates.
Vector6d MotionToChild(const Matrix3d& r, const Vector3d& p, const Vector6d& m) {
  Vector6d out;
  const Vector3d w = m.tail<3>();
  out.head<3>().noalias() = r.transpose() * (m.head<3>() + w.cross(p));
  out.tail<3>().noalias() = r.transpose() * w;
  return out;
}

// Force vector f (child coordinates, moment about the child origin) in parent coordinates,
// moment about the parent origin.
Vector6d ForceToParent(const Matrix3d& r, const Vector3d& p, const Vector6d& f) {
  Vector6d out;
  out.head<3>().noalias() = r * f.head<3>();
  out.tail<3>().noalias() = r * f.tail<3>();
  out.tail<3>() += p.cross(out.head<3>());
  return out;
}

// Inertia given in a child frame (axes r, origin p in the parent) re-expressed in the parent.
void AddInertiaToParent(const Matrix3d& r, const Vector3d& p, const SpatialInertia& child,
                        SpatialInertia& parent) {
  const Vector3d h_rot = r * child.h;
  parent.m += child.m;
  parent.h += child.m * p + h_rot;
  parent.i_o.noalias() += r * child.i_o * r.transpose();
  parent.i_o += child.m * ParallelAxis(p);
  parent.i_o += 2.0 * p.dot(h_rot) * Matrix3d::Identity() - h_rot * p.transpose() -
                p * h_rot.transpose();
}

// Spatial inertia times motion: momentum [m v + omega x h; h x v + I_o omega].
Vector6d InertiaTimes(const SpatialInertia& in, const Vector6d& m) {
  Vector6d out;
  const Vector3d v = m.head<3>(), w = m.tail<3>();
  out.head<3>() = in.m * v + w.cross(in.h);
  out.tail<3>().noalias() = in.i_o * w;
  out.tail<3>() += in.h.cross(v);
  return out;
}

// Spatial force cross product m x* f.
Vector6d CrossForce(const Vector6d& m, const Vector6d& f) {
  Vector6d out;
  const Vector3d v = m.head<3>(), w = m.tail<3>();
  out.head<3>() = w.cross(f.head<3>());
  out.tail<3>() = w.cross(f.tail<3>()) + v.cross(f.head<3>());
  return out;
}

Matrix3d AxisRotation(const Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

}  // namespace

RobotData::RobotData(const RobotModel& model) {
  for (int i = 0; i < kNumLinks; ++i) {
    const Link& link = model.links[i];
    parent[i] = link.parent;
    const bool ordered = (i == 0) ? link.parent == -1 : (link.parent >= 0 && link.parent < i);
    if (!ordered) {
      throw common::ConfigError(model.urdf_path, "link " + link.name,
                                "parent index " + std::to_string(link.parent) +
                                    " breaks the parent-before-child link order");
    }
    const LinkInertia& li = link.inertia;
    inertia[i].m = li.mass;
    inertia[i].h = li.mass * li.com;
    inertia[i].i_o = li.inertia_com + li.mass * ParallelAxis(li.com);
    p_parent[i] = link.joint_origin;
    r_parent[i] = link.joint_rotation;
    if (i > 0) {
      const double n = link.joint_axis.norm();
      if (!(n > 0.5 && n < 2.0)) {
        throw common::ConfigError(model.urdf_path, "joint " + link.joint_name,
                                  "joint axis must be a unit vector");
      }
      axis[i] = link.joint_axis / n;
    } else {
      axis[i].setZero();
    }
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const int shank = 1 + 3 * leg + 2;
    contact_link[ContactIndex(leg, ContactKind::kFoot)] = shank;
    contact_offset[ContactIndex(leg, ContactKind::kFoot)] = model.legs.foot_in_knee[leg];
    contact_link[ContactIndex(leg, ContactKind::kKnee)] = shank;
    contact_offset[ContactIndex(leg, ContactKind::kKnee)].setZero();
  }
  for (int j = 0; j < kNumJoints; ++j) armature(j) = model.Joint(j).ReflectedInertia();
  gravity = model.gravity;
  for (int i = 0; i < kNumLinks; ++i) {
    r_world[i].setIdentity();
    p_world[i].setZero();
    vel[i].setZero();
    acc_vp[i].setZero();
    force[i].setZero();
  }
  llt.compute(MassMatrixType::Identity());
}

Eigen::Matrix3d RotationWB(const MultibodyState& state) {
  return state.quat_WB.normalized().toRotationMatrix();
}

void ForwardKinematics(const RobotModel& model, RobotData& data, const MultibodyState& state) {
  data.r_world[0] = RotationWB(state);
  data.p_world[0] = state.p_W;
  data.vel[0] = state.v.head<6>();
  data.acc_vp[0].setZero();
  for (int i = 1; i < kNumLinks; ++i) {
    const int j = i - 1;
    const int p = data.parent[i];
    data.r_parent[i].noalias() =
        model.links[i].joint_rotation * AxisRotation(data.axis[i], state.q(j));
    const Matrix3d& r = data.r_parent[i];
    const Vector3d& pp = data.p_parent[i];
    data.r_world[i].noalias() = data.r_world[p] * r;
    data.p_world[i].noalias() = data.r_world[p] * pp;
    data.p_world[i] += data.p_world[p];
    const Vector3d w_joint = state.v(6 + j) * data.axis[i];
    Vector6d& vi = data.vel[i];
    vi = MotionToChild(r, pp, data.vel[p]);
    vi.tail<3>() += w_joint;
    // a_i = X a_parent + v_i x (S qdot): [v_i,lin x w_joint; omega_i x w_joint].
    Vector6d& ai = data.acc_vp[i];
    ai = MotionToChild(r, pp, data.acc_vp[p]);
    ai.head<3>() += vi.head<3>().cross(w_joint);
    ai.tail<3>() += vi.tail<3>().cross(w_joint);
  }
}

const MassMatrixType& MassMatrix(const RobotModel& /*model*/, RobotData& data) {
  for (int i = 0; i < kNumLinks; ++i) data.composite[i] = data.inertia[i];
  for (int i = kNumLinks - 1; i > 0; --i) {
    AddInertiaToParent(data.r_parent[i], data.p_parent[i], data.composite[i],
                       data.composite[data.parent[i]]);
  }
  MassMatrixType& m = data.mass_matrix;
  for (int i = kNumLinks - 1; i > 0; --i) {
    const int col = 6 + i - 1;
    const Vector3d& a = data.axis[i];
    const SpatialInertia& ic = data.composite[i];
    // F = Ic S with S = [0; a]: [a x h; I_o a].
    Vector6d f;
    f.head<3>() = a.cross(ic.h);
    f.tail<3>().noalias() = ic.i_o * a;
    m(col, col) = a.dot(f.tail<3>()) + data.armature(i - 1);
    int k = i;
    while (data.parent[k] != 0) {
      f = ForceToParent(data.r_parent[k], data.p_parent[k], f);
      k = data.parent[k];
      const double mij = data.axis[k].dot(f.tail<3>());
      m(col, 6 + k - 1) = mij;
      m(6 + k - 1, col) = mij;
    }
    f = ForceToParent(data.r_parent[k], data.p_parent[k], f);
    m.block<6, 1>(0, col) = f;
    m.block<1, 6>(col, 0) = f.transpose();
  }
  // Entries coupling joints on different branches are never written: they stay zero from
  // the RobotData constructor (the topology is fixed per data).
  const SpatialInertia& base = data.composite[0];
  const Matrix3d h_skew = Skew<double>(base.h);
  m.block<3, 3>(0, 0) = base.m * Matrix3d::Identity();
  m.block<3, 3>(0, 3) = -h_skew;
  m.block<3, 3>(3, 0) = h_skew;
  m.block<3, 3>(3, 3) = base.i_o;
  return m;
}

const MassMatrixType& MassMatrix(const RobotModel& model, RobotData& data,
                                 const MultibodyState& state) {
  ForwardKinematics(model, data, state);
  return MassMatrix(model, data);
}

const VelocityVector& BiasForces(const RobotModel& /*model*/, RobotData& data) {
  const Vector3d g_up(0.0, 0.0, data.gravity);
  for (int i = 0; i < kNumLinks; ++i) {
    Vector6d a = data.acc_vp[i];
    a.head<3>().noalias() += data.r_world[i].transpose() * g_up;
    const Vector6d& v = data.vel[i];
    data.force[i] = InertiaTimes(data.inertia[i], a) +
                    CrossForce(v, InertiaTimes(data.inertia[i], v));
  }
  for (int i = kNumLinks - 1; i > 0; --i) {
    data.bias(6 + i - 1) = data.axis[i].dot(data.force[i].tail<3>());
    data.force[data.parent[i]] += ForceToParent(data.r_parent[i], data.p_parent[i], data.force[i]);
  }
  data.bias.head<6>() = data.force[0];
  return data.bias;
}

const VelocityVector& BiasForces(const RobotModel& model, RobotData& data,
                                 const MultibodyState& state) {
  ForwardKinematics(model, data, state);
  return BiasForces(model, data);
}

Eigen::Vector3d ContactPosition(const RobotData& data, int contact) {
  const int l = data.contact_link[contact];
  return data.p_world[l] + data.r_world[l] * data.contact_offset[contact];
}

ContactJacobianType ContactJacobian(const RobotModel& /*model*/, const RobotData& data,
                                    int contact) {
  ContactJacobianType jac = ContactJacobianType::Zero();
  const Vector3d pt = ContactPosition(data, contact);
  const Matrix3d& r0 = data.r_world[0];
  jac.block<3, 3>(0, 0) = r0;
  // pdot = R v_B + (R omega_B) x (pt - p0) = R v_B - [pt - p0]x R omega_B.
  jac.block<3, 3>(0, 3).noalias() = -Skew<double>(Vector3d(pt - data.p_world[0])) * r0;
  int k = data.contact_link[contact];
  while (k != 0) {
    const Vector3d a_w = data.r_world[k] * data.axis[k];
    jac.col(6 + k - 1) = a_w.cross(pt - data.p_world[k]);
    k = data.parent[k];
  }
  return jac;
}

Eigen::Vector3d ContactJdotV(const RobotData& data, int contact) {
  const int l = data.contact_link[contact];
  const Vector3d& r = data.contact_offset[contact];
  const Vector6d& v = data.vel[l];
  const Vector6d& a = data.acc_vp[l];
  const Vector3d w = v.tail<3>();
  // Classical acceleration of a body-fixed point from the spatial acceleration (vdot = 0).
  const Vector3d acc_local =
      a.head<3>() + a.tail<3>().cross(r) + w.cross(v.head<3>() + w.cross(r));
  return data.r_world[l] * acc_local;
}

const VelocityVector& ForwardDynamics(const RobotModel& model, RobotData& data,
                                      const MultibodyState& state, const JointVector& tau,
                                      const ContactForces* contact_forces) {
  ForwardKinematics(model, data, state);
  MassMatrix(model, data);
  BiasForces(model, data);
  data.generalized_force = -data.bias;
  data.generalized_force.tail<kNumJoints>() += tau;
  if (contact_forces != nullptr) {
    for (int c = 0; c < kNumContactPoints; ++c) {
      const Vector3d& f = (*contact_forces)[c];
      if (f.isZero(0.0)) continue;
      data.generalized_force.noalias() += ContactJacobian(model, data, c).transpose() * f;
    }
  }
  data.llt.compute(data.mass_matrix);
  data.vdot = data.llt.solve(data.generalized_force);
  return data.vdot;
}

double KineticEnergy(const RobotModel& model, RobotData& data, const VelocityVector& v) {
  MassMatrix(model, data);
  return 0.5 * v.dot(data.mass_matrix * v);
}

CompositeInertiaResult CompositeInertia(const RobotModel& model, RobotData& data,
                                        const JointVector& q) {
  MultibodyState state;
  state.q = q;
  ForwardKinematics(model, data, state);
  MassMatrix(model, data);
  const SpatialInertia& base = data.composite[0];
  CompositeInertiaResult out;
  out.mass = base.m;
  out.com_B = base.h / base.m;
  out.inertia_com_B = base.i_o - base.m * ParallelAxis(out.com_B);
  return out;
}

}  // namespace landkit::plant
