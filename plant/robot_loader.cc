#include "plant/robot_loader.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <vector>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include "toolkit/common/error.h"
#include "toolkit/common/text_file.h"
#include "toolkit/common/yaml_config.h"

namespace landkit::plant {

namespace {

using common::ConfigError;

constexpr const char* kUrdfLegNames[kNumLegs] = {"FR", "FL", "HR", "HL"};
constexpr const char* kJointTypeNames[kJointsPerLeg] = {"abad", "hip", "knee"};
constexpr const char* kLinkSuffix[kJointsPerLeg] = {"abad", "thigh", "shank"};
// Structural tolerance for "zero" offsets and unit axes: the URDF is written with ~10
// significant digits, so anything above 1e-9 is a real deviation, not round-off.
constexpr double kStructTol = 1e-9;

std::string Num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

std::string Vec(const Eigen::Vector3d& v) {
  return "(" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + ")";
}

Eigen::Vector3d ToEigen(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

Eigen::Matrix3d ToEigen(const urdf::Rotation& r) {
  return Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
}

bool AllFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

// urdfdom reports bad XML and unparsable numbers only on the console and returns null. This
// pre-pass (TinyXML, which urdfdom itself uses) turns them into one ConfigError with the line
// and the enclosing link or joint: XML syntax errors, and numeric attributes that are not
// finite numbers (urdfdom would reject "nan" as text, but we say where it is).
void PrecheckUrdfXml(const std::string& file, const std::string& xml) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    throw ConfigError(file + ":" + std::to_string(doc.ErrorRow()) + ": malformed XML: " +
                      doc.ErrorDesc());
  }
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Value()) != "robot") {
    throw ConfigError(file + ": not a URDF (the root element must be <robot>)");
  }
  static const std::set<std::string> kNumeric = {
      "value", "ixx", "ixy", "ixz", "iyy", "iyz", "izz", "xyz", "rpy", "lower", "upper",
      "effort", "velocity", "radius", "size", "length", "damping", "friction"};
  for (const TiXmlElement* top = robot->FirstChildElement(); top != nullptr;
       top = top->NextSiblingElement()) {
    const char* name = top->Attribute("name");
    const std::string where = std::string(top->Value()) + " " + (name ? name : "<unnamed>");
    // Depth-first over the element's descendants (and itself).
    std::vector<const TiXmlElement*> stack = {top};
    while (!stack.empty()) {
      const TiXmlElement* e = stack.back();
      stack.pop_back();
      for (const TiXmlAttribute* a = e->FirstAttribute(); a != nullptr; a = a->Next()) {
        if (!kNumeric.count(a->Name()) || std::string(e->Value()) == "material") continue;
        std::istringstream tokens(a->Value());
        std::string tok;
        while (tokens >> tok) {
          char* end = nullptr;
          const double v = std::strtod(tok.c_str(), &end);
          if (end == tok.c_str() || *end != '\0' || !std::isfinite(v)) {
            throw ConfigError(file, where,
                              "<" + std::string(e->Value()) + "> attribute " + a->Name() +
                                  " must be finite numbers, got '" + a->Value() + "' (line " +
                                  std::to_string(e->Row()) + ")");
          }
        }
      }
      for (const TiXmlElement* c = e->FirstChildElement(); c != nullptr;
           c = c->NextSiblingElement()) {
        stack.push_back(c);
      }
    }
  }
}

// Expected names in model order: link i (1..12) is moved by joint i-1.
std::string LinkName(int leg, int type) {
  return std::string(kUrdfLegNames[leg]) + "_" + kLinkSuffix[type];
}
std::string JointName(int leg, int type) {
  return std::string(kUrdfLegNames[leg]) + "_" + kJointTypeNames[type] + "_joint";
}

const urdf::Collision* FindCollision(const urdf::Link& link, const std::string& name) {
  for (const auto& c : link.collision_array) {
    if (c && c->name == name) return c.get();
  }
  return nullptr;
}

// A named sphere on `link`: returns its centre in the link frame and its radius.
void ReadSphere(const std::string& file, const urdf::Link& link, const std::string& name,
                Eigen::Vector3d* centre, double* radius) {
  const urdf::Collision* c = FindCollision(link, name);
  if (c == nullptr) {
    throw ConfigError(file, "link " + link.name,
                      "missing collision sphere named '" + name + "'");
  }
  const auto* s = dynamic_cast<const urdf::Sphere*>(c->geometry.get());
  if (s == nullptr) {
    throw ConfigError(file, "link " + link.name + ": collision " + name, "expected a sphere");
  }
  *centre = ToEigen(c->origin.position);
  *radius = s->radius;
  if (!AllFinite(*centre) || !std::isfinite(*radius) || *radius <= 0.0) {
    throw ConfigError(file, "link " + link.name + ": collision " + name,
                      "expected a finite centre and a positive radius, got centre " +
                          Vec(*centre) + " radius " + Num(*radius));
  }
}

LinkInertia ReadInertia(const std::string& file, const urdf::Link& link) {
  const std::string where = "link " + link.name;
  if (!link.inertial) throw ConfigError(file, where, "missing <inertial>");
  const urdf::Inertial& in = *link.inertial;
  if (!std::isfinite(in.mass) || in.mass <= 0.0) {
    throw ConfigError(file, where, "mass must be positive and finite, got " + Num(in.mass));
  }
  Eigen::Matrix3d i_frame;
  i_frame << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::Vector3d com = ToEigen(in.origin.position);
  if (!AllFinite(com)) throw ConfigError(file, where, "inertial origin is not finite");
  // URDF gives the inertia in the <inertial><origin> frame; the model stores it in link axes.
  const Eigen::Matrix3d r = ToEigen(in.origin.rotation);
  if (!r.allFinite()) throw ConfigError(file, where, "inertial rpy is not finite");
  LinkInertia li;
  li.mass = in.mass;
  li.com = com;
  li.inertia_com = r * i_frame * r.transpose();
  const std::string problem = InertiaProblem(li.inertia_com);
  if (!problem.empty()) throw ConfigError(file, where, "inertia " + problem);
  return li;
}

}  // namespace

std::string InertiaProblem(const Eigen::Matrix3d& inertia) {
  if (!inertia.allFinite()) return "is not finite";
  const double scale = inertia.cwiseAbs().maxCoeff();
  if (scale <= 0.0) return "is zero";
  if ((inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    return "is not symmetric";
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(inertia);
  const Eigen::Vector3d l = es.eigenvalues();  // ascending
  if (!(l(0) > 0.0)) return "is not positive definite (smallest principal moment " + Num(l(0)) + ")";
  if (l(0) + l(1) < l(2) * (1.0 - 1e-12)) {
    return "violates the triangle inequality of its principal moments (" + Num(l(0)) + " + " +
           Num(l(1)) + " < " + Num(l(2)) + "), which no rigid body can have";
  }
  return "";
}

RobotModel LoadRobotModel(const std::string& robot_dir) {
  return LoadRobotModel(robot_dir + "/" + kRobotUrdfFile, robot_dir + "/" + kRobotYamlFile);
}

RobotModel LoadRobotModel(const std::string& urdf_path, const std::string& yaml_path) {
  RobotModel model;
  model.urdf_path = urdf_path;
  model.actuator_path = yaml_path;
  const std::string& uf = urdf_path;

  // ---- URDF --------------------------------------------------------------------------------
  const std::string xml = common::ReadText(urdf_path);
  PrecheckUrdfXml(uf, xml);
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  if (!urdf) {
    throw ConfigError(uf + ": not a valid URDF (malformed XML or broken link/joint tree; "
                           "urdfdom's diagnostic, if any, is printed above)");
  }
  model.name = urdf->getName();

  // Exactly the expected links and joints, nothing else.
  std::set<std::string> want_links = {"trunk"};
  std::set<std::string> want_joints;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int t = 0; t < kJointsPerLeg; ++t) {
      want_links.insert(LinkName(leg, t));
      want_joints.insert(JointName(leg, t));
    }
  }
  for (const std::string& name : want_links) {
    if (urdf->links_.find(name) == urdf->links_.end()) {
      throw ConfigError(uf, "link " + name, "missing (expected 13 links: trunk and "
                                            "<leg>_abad/_thigh/_shank for legs FR, FL, HR, HL)");
    }
  }
  for (const auto& [name, link] : urdf->links_) {
    if (!want_links.count(name)) {
      throw ConfigError(uf, "link " + name, "unexpected link (the model has exactly 13)");
    }
  }
  for (const std::string& name : want_joints) {
    if (urdf->joints_.find(name) == urdf->joints_.end()) {
      throw ConfigError(uf, "joint " + name, "missing");
    }
  }
  for (const auto& [name, joint] : urdf->joints_) {
    if (!want_joints.count(name)) {
      throw ConfigError(uf, "joint " + name, "unexpected joint (the model has exactly 12)");
    }
  }
  if (!urdf->getRoot() || urdf->getRoot()->name != "trunk") {
    throw ConfigError(uf, "link trunk", "must be the root of the tree");
  }

  // Trunk.
  const urdf::Link& trunk = *urdf->links_.at("trunk");
  Link& base = model.links[0];
  base.name = "trunk";
  base.parent = -1;
  base.inertia = ReadInertia(uf, trunk);
  {
    const urdf::Collision* c = FindCollision(trunk, "trunk_box");
    const auto* box = c ? dynamic_cast<const urdf::Box*>(c->geometry.get()) : nullptr;
    if (box == nullptr) {
      throw ConfigError(uf, "link trunk", "missing collision box named 'trunk_box'");
    }
    model.contact.trunk_box = ToEigen(box->dim);
    if (!AllFinite(model.contact.trunk_box) || model.contact.trunk_box.minCoeff() <= 0.0 ||
        ToEigen(c->origin.position).norm() > kStructTol ||
        !ToEigen(c->origin.rotation).isIdentity(kStructTol)) {
      throw ConfigError(uf, "link trunk: collision trunk_box",
                        "expected positive finite sizes, centred and aligned with the trunk");
    }
  }

  // Joint limits per type, required identical across legs (RobotModel holds one set per type).
  std::array<std::array<double, 4>, kJointsPerLeg> lim{};  // lower, upper, effort, velocity
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int t = 0; t < kJointsPerLeg; ++t) {
      const int idx = 1 + kJointsPerLeg * leg + t;
      const std::string jname = JointName(leg, t);
      const std::string where = "joint " + jname;
      const urdf::Joint& j = *urdf->joints_.at(jname);
      const std::string parent_name = t == 0 ? std::string("trunk") : LinkName(leg, t - 1);
      if (j.type != urdf::Joint::REVOLUTE) throw ConfigError(uf, where, "must be revolute");
      if (j.parent_link_name != parent_name || j.child_link_name != LinkName(leg, t)) {
        throw ConfigError(uf, where,
                          "must connect parent " + parent_name + " to child " + LinkName(leg, t) +
                              ", got " + j.parent_link_name + " -> " + j.child_link_name);
      }
      Link& link = model.links[idx];
      link.name = LinkName(leg, t);
      link.joint_name = jname;
      link.parent = t == 0 ? 0 : idx - 1;
      link.joint_origin = ToEigen(j.parent_to_joint_origin_transform.position);
      link.joint_rotation = ToEigen(j.parent_to_joint_origin_transform.rotation);
      link.joint_axis = ToEigen(j.axis);
      if (!AllFinite(link.joint_origin) || !link.joint_rotation.allFinite()) {
        throw ConfigError(uf, where, "origin is not finite");
      }
      if (!AllFinite(link.joint_axis) || std::abs(link.joint_axis.norm() - 1.0) > kStructTol) {
        throw ConfigError(uf, where, "axis must be a unit vector, got " + Vec(link.joint_axis));
      }
      // The convention of leg_kinematics.h: ab/ad about +x, hip and knee about -y, frames
      // parallel to the trunk at q = 0.
      const Eigen::Vector3d want_axis =
          t == 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d(-Eigen::Vector3d::UnitY());
      if ((link.joint_axis - want_axis).norm() > kStructTol) {
        throw ConfigError(uf, where,
                          "axis must be " + Vec(want_axis) + " (the convention of "
                          "leg_kinematics.h), got " + Vec(link.joint_axis));
      }
      if (!link.joint_rotation.isIdentity(kStructTol)) {
        throw ConfigError(uf, where, "origin rpy must be zero (joint frames parallel to the "
                                     "trunk at q = 0, as leg_kinematics.h assumes)");
      }
      if (!j.limits) throw ConfigError(uf, where, "missing <limit>");
      const double lo = j.limits->lower, hi = j.limits->upper;
      const double eff = j.limits->effort, vel = j.limits->velocity;
      if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
        throw ConfigError(uf, where, "limits must be finite with lower < upper, got [" +
                                         Num(lo) + ", " + Num(hi) + "]");
      }
      if (!std::isfinite(eff) || eff <= 0.0 || !std::isfinite(vel) || vel <= 0.0) {
        throw ConfigError(uf, where, "effort and velocity limits must be positive, got " +
                                         Num(eff) + ", " + Num(vel));
      }
      const std::array<double, 4> this_lim = {lo, hi, eff, vel};
      if (leg == 0) {
        lim[t] = this_lim;
      } else if (this_lim != lim[t]) {
        throw ConfigError(uf, where, std::string("limits differ from ") + JointName(0, t) +
                                         " (one set of limits per joint type is supported)");
      }
      link.inertia = ReadInertia(uf, *urdf->links_.at(link.name));
    }
  }

  // Leg geometry from the joint origins and the foot spheres; the structure the IK assumes.
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const int base_idx = 1 + kJointsPerLeg * leg;
    model.legs.abad_in_body[leg] = model.links[base_idx].joint_origin;
    model.legs.hip_in_abad[leg] = model.links[base_idx + 1].joint_origin;
    model.legs.knee_in_hip[leg] = model.links[base_idx + 2].joint_origin;
    const Eigen::Vector3d& h = model.legs.hip_in_abad[leg];
    const Eigen::Vector3d& k = model.legs.knee_in_hip[leg];
    if (std::abs(h.x()) > kStructTol || std::abs(h.z()) > kStructTol) {
      throw ConfigError(uf, "joint " + JointName(leg, 1),
                        "origin must be a pure y offset in the ab/ad frame, got " + Vec(h));
    }
    if (std::abs(k.x()) > kStructTol || !(k.z() < 0.0)) {
      throw ConfigError(uf, "joint " + JointName(leg, 2),
                        "origin must lie along -z of the thigh (x = 0, z < 0), got " + Vec(k));
    }
    const urdf::Link& thigh = *urdf->links_.at(LinkName(leg, 1));
    const urdf::Link& shank = *urdf->links_.at(LinkName(leg, 2));
    Eigen::Vector3d knee_centre, foot_centre;
    double knee_r = 0.0, foot_r = 0.0;
    ReadSphere(uf, thigh, std::string(kUrdfLegNames[leg]) + "_knee", &knee_centre, &knee_r);
    ReadSphere(uf, shank, std::string(kUrdfLegNames[leg]) + "_foot", &foot_centre, &foot_r);
    if ((knee_centre - k).norm() > kStructTol) {
      throw ConfigError(uf, "link " + thigh.name + ": collision " + kUrdfLegNames[leg] + "_knee",
                        "must be centred on the knee joint " + Vec(k) + ", got " +
                            Vec(knee_centre));
    }
    if (std::abs(foot_centre.x()) > kStructTol || !(foot_centre.z() < 0.0)) {
      throw ConfigError(uf, "link " + shank.name + ": collision " + kUrdfLegNames[leg] + "_foot",
                        "foot point must lie along -z of the shank (x = 0, z < 0), got " +
                            Vec(foot_centre));
    }
    model.legs.foot_in_knee[leg] = foot_centre;
    if (leg == 0) {
      model.contact.foot_radius = foot_r;
      model.contact.knee_radius = knee_r;
    } else if (foot_r != model.contact.foot_radius || knee_r != model.contact.knee_radius) {
      throw ConfigError(uf, "link " + shank.name,
                        "foot/knee sphere radii differ between legs (one radius is supported)");
    }
  }

  // ---- YAML --------------------------------------------------------------------------------
  common::YamlReader y = common::YamlReader::FromFile(yaml_path);
  model.gravity = y.DoubleInRange("gravity", 0.0, 100.0);
  {
    common::YamlReader m = y.Child("motor");
    model.motor.kt = m.PositiveDouble("kt");
    model.motor.resistance = m.PositiveDouble("resistance");
    model.motor.battery_voltage = m.PositiveDouble("battery_voltage");
    model.motor.max_torque = m.PositiveDouble("max_torque");
  }
  common::YamlReader act = y.Child("actuators");
  common::YamlReader opt = y.Child("optimizer_joint_limits");
  const Eigen::Vector3d nominal = y.Vector3("nominal_joint_angles");
  const Eigen::Vector3d hip_fl = y.Vector3("srbm_hip_front_left");
  for (int t = 0; t < kJointsPerLeg; ++t) {
    common::YamlReader a = act.Child(kJointTypeNames[t]);
    JointTypeParams& p = model.joint_types[t];
    p.gear_ratio = a.PositiveDouble("gear_ratio");
    p.rotor_inertia = a.DoubleInRange("rotor_inertia", 0.0, 1.0);
    p.torque_limit = a.PositiveDouble("torque_limit");
    p.motor_torque_limit = a.PositiveDouble("motor_torque_limit");
    p.damping = a.DoubleInRange("damping", 0.0, 1e3);
    p.dry_friction = a.DoubleInRange("dry_friction", 0.0, 1e3);
    p.q_min = lim[t][0];
    p.q_max = lim[t][1];
    p.velocity_limit = lim[t][3];
    if (p.torque_limit > p.motor_torque_limit * p.gear_ratio) {
      throw a.Error("torque_limit", "the board clamp " + Num(p.torque_limit) +
                                        " N m exceeds the physical limit motor_torque_limit x "
                                        "gear_ratio = " +
                                        Num(p.motor_torque_limit * p.gear_ratio) + " N m");
    }
    if (p.torque_limit != lim[t][2]) {
      throw a.Error("torque_limit", "must equal the URDF effort limit of " + JointName(0, t) +
                                        " in " + uf + " (" + Num(lim[t][2]) + "), got " +
                                        Num(p.torque_limit));
    }
    const std::vector<double> range = opt.DoubleVector(kJointTypeNames[t], 2, 2);
    if (!(range[0] < range[1]) || range[0] < p.q_min || range[1] > p.q_max) {
      throw opt.Error(kJointTypeNames[t],
                      "expected [lower, upper] with lower < upper inside the URDF limits [" +
                          Num(p.q_min) + ", " + Num(p.q_max) + "]");
    }
    model.nlp_q_min[t] = range[0];
    model.nlp_q_max[t] = range[1];
    if (nominal(t) < p.q_min || nominal(t) > p.q_max) {
      throw y.Error("nominal_joint_angles", std::string("the ") + kJointTypeNames[t] +
                                                " angle " + Num(nominal(t)) +
                                                " lies outside the URDF limits");
    }
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    model.nominal_q.segment<3>(kJointsPerLeg * leg) = nominal;
    const double sx = leg < 2 ? 1.0 : -1.0;
    model.srbm_hip_in_body[leg] = Eigen::Vector3d(sx * hip_fl.x(), SideSign(leg) * hip_fl.y(),
                                                  hip_fl.z());
  }
  y.Finish();
  return model;
}

}  // namespace landkit::plant
