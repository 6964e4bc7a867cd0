// Tests of LoadRobotModel (plant/robot_loader.h) on the default Mini Cheetah description and on
// malformed copies of it written to a temporary directory.
#include "plant/robot_loader.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <unistd.h>

#include "toolkit/common/error.h"
#include "toolkit/common/text_file.h"

namespace landkit::plant {
namespace {

const std::string kRobotDir = LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah";
const char* const kLegs[kNumLegs] = {"FR", "FL", "HR", "HL"};

// A temporary directory holding a copy of the robot files, removed at the end of the test.
class TempRobot {
 public:
  TempRobot() {
    static int counter = 0;
    dir_ = std::filesystem::temp_directory_path() /
           ("landkit_robot_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(dir_);
    urdf_ = common::ReadText(kRobotDir + "/mini_cheetah.urdf");
    yaml_ = common::ReadText(kRobotDir + "/robot.yaml");
  }
  ~TempRobot() { std::filesystem::remove_all(dir_); }
  std::string& urdf() { return urdf_; }
  std::string& yaml() { return yaml_; }
  std::string urdf_path() const { return (dir_ / "mini_cheetah.urdf").string(); }
  std::string yaml_path() const { return (dir_ / "robot.yaml").string(); }
  // Writes both files and loads them; returns the ConfigError message ("" if it loaded).
  std::string LoadError() {
    std::ofstream(urdf_path()) << urdf_;
    std::ofstream(yaml_path()) << yaml_;
    try {
      LoadRobotModel(dir_.string());
    } catch (const common::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  RobotModel Load() {
    std::ofstream(urdf_path()) << urdf_;
    std::ofstream(yaml_path()) << yaml_;
    return LoadRobotModel(dir_.string());
  }

 private:
  std::filesystem::path dir_;
  std::string urdf_, yaml_;
};

// Replaces the first occurrence of `from` (which must exist) in `text`.
void ReplaceOnce(std::string& text, const std::string& from, const std::string& to) {
  const std::size_t pos = text.find(from);
  ASSERT_NE(pos, std::string::npos) << "test setup: '" << from << "' not found";
  text.replace(pos, from.size(), to);
}

// Removes the element starting at `open` up to and including the next `close`.
void RemoveElement(std::string& text, const std::string& open, const std::string& close) {
  const std::size_t a = text.find(open);
  ASSERT_NE(a, std::string::npos) << open;
  const std::size_t b = text.find(close, a);
  ASSERT_NE(b, std::string::npos) << close;
  text.erase(a, b + close.size() - a);
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// ---------------------------------------------------------------------------------------------

TEST(RobotLoader, DefaultRobotStructure) {
  const RobotModel m = LoadRobotModel(kRobotDir);
  EXPECT_EQ(m.name, "mini_cheetah");
  EXPECT_EQ(m.urdf_path, kRobotDir + "/mini_cheetah.urdf");
  EXPECT_EQ(m.actuator_path, kRobotDir + "/robot.yaml");
  EXPECT_NEAR(m.TotalMass(), 8.91, 0.01);
  EXPECT_NEAR(m.TotalMass(), 3.3 + 12 * 0.055 + 4 * (0.54 + 0.634 + 0.064), 1e-12);
  ASSERT_EQ(m.links.size(), 13u);
  EXPECT_EQ(m.links[0].name, "trunk");
  EXPECT_EQ(m.links[0].parent, -1);
  const char* const suffix[3] = {"abad", "thigh", "shank"};
  const char* const joint[3] = {"abad", "hip", "knee"};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int t = 0; t < 3; ++t) {
      const Link& l = m.links[1 + 3 * leg + t];
      EXPECT_EQ(l.name, std::string(kLegs[leg]) + "_" + suffix[t]);
      EXPECT_EQ(l.joint_name, std::string(kLegs[leg]) + "_" + joint[t] + "_joint");
      EXPECT_EQ(l.parent, t == 0 ? 0 : 3 * leg + t);
      EXPECT_TRUE(l.joint_rotation.isIdentity(0.0));
      const Eigen::Vector3d axis = t == 0 ? Eigen::Vector3d(1, 0, 0) : Eigen::Vector3d(0, -1, 0);
      EXPECT_EQ(l.joint_axis, axis) << l.name;
    }
    // Leg order: FR front right, FL front left, HR hind right, HL hind left.
    const Eigen::Vector3d a = m.legs.abad_in_body[leg];
    EXPECT_EQ(a, Eigen::Vector3d(leg < 2 ? 0.19 : -0.19, SideSign(leg) * 0.049, 0.0));
    EXPECT_EQ(m.legs.hip_in_abad[leg], Eigen::Vector3d(0, SideSign(leg) * 0.062, 0));
    EXPECT_EQ(m.legs.knee_in_hip[leg], Eigen::Vector3d(0, 0, -0.209));
    EXPECT_EQ(m.legs.foot_in_knee[leg], Eigen::Vector3d(0, SideSign(leg) * 0.004, -0.195));
    EXPECT_EQ(m.srbm_hip_in_body[leg],
              Eigen::Vector3d(leg < 2 ? 0.19 : -0.19, SideSign(leg) * 0.1, 0.0));
    EXPECT_EQ(m.nominal_q.segment<3>(3 * leg), Eigen::Vector3d(0.0, -1.45, 2.65));
  }
  EXPECT_EQ(m.contact.trunk_box, Eigen::Vector3d(0.38, 0.098, 0.10));
  EXPECT_EQ(m.contact.foot_radius, 0.02);
  EXPECT_EQ(m.contact.knee_radius, 0.02);
  EXPECT_EQ(m.gravity, 9.81);
}

TEST(RobotLoader, DefaultRobotActuatorsAndLimits) {
  const RobotModel m = LoadRobotModel(kRobotDir);
  const double gear[3] = {6.0, 6.0, 9.33}, clamp[3] = {17.0, 17.0, 26.0};
  // Reflected rotor inertia gr^2 * 63e-6 ~ 2.27e-3 (ab/ad, hip), 5.48e-3 (knee).
  const double reflected[3] = {2.27e-3, 2.27e-3, 5.48e-3};
  for (int t = 0; t < 3; ++t) {
    const JointTypeParams& p = m.joint_types[t];
    EXPECT_EQ(p.gear_ratio, gear[t]);
    EXPECT_EQ(p.rotor_inertia, 63e-6);
    EXPECT_NEAR(p.ReflectedInertia(), reflected[t], 5e-6);
    EXPECT_NEAR(p.ReflectedInertia(), gear[t] * gear[t] * 63e-6, 1e-18);
    EXPECT_EQ(p.torque_limit, clamp[t]);
    EXPECT_EQ(p.motor_torque_limit, 3.0);
    EXPECT_LE(p.torque_limit, p.motor_torque_limit * p.gear_ratio);
    EXPECT_EQ(p.damping, 0.01);
    EXPECT_EQ(p.dry_friction, 0.2);
    EXPECT_LT(p.q_min, p.q_max);
    EXPECT_GT(p.velocity_limit, 0.0);
    // The optimizer's limits lie inside the URDF's, and so does the nominal pose.
    EXPECT_GE(m.nlp_q_min[t], p.q_min);
    EXPECT_LE(m.nlp_q_max[t], p.q_max);
    EXPECT_GE(m.nominal_q(t), p.q_min);
    EXPECT_LE(m.nominal_q(t), p.q_max);
  }
  EXPECT_EQ(&m.Joint(11), &m.joint_types[2]);
  EXPECT_NEAR(m.nlp_q_max[0], M_PI / 3, 1e-15);
  EXPECT_NEAR(m.nlp_q_min[1], -M_PI / 2, 1e-15);
  EXPECT_EQ(m.nlp_q_min[2], 0.0);
  EXPECT_NEAR(m.nlp_q_max[2], 3 * M_PI / 4, 1e-15);
  EXPECT_EQ(m.motor.kt, 0.05);
  EXPECT_EQ(m.motor.resistance, 0.173);
  EXPECT_EQ(m.motor.battery_voltage, 24.0);
  EXPECT_EQ(m.motor.max_torque, 3.0);
}

TEST(RobotLoader, InertiasAreValidAndMirrored) {
  const RobotModel m = LoadRobotModel(kRobotDir);
  for (const Link& l : m.links) EXPECT_EQ(InertiaProblem(l.inertia.inertia_com), "") << l.name;
  const Eigen::Matrix3d s = Eigen::Vector3d(1, -1, 1).asDiagonal();
  for (int t = 0; t < 3; ++t) {
    for (int right : {0, 2}) {  // FR vs FL, HR vs HL: mirrored about the sagittal plane
      const LinkInertia& r = m.links[1 + 3 * right + t].inertia;
      const LinkInertia& l = m.links[1 + 3 * (right + 1) + t].inertia;
      EXPECT_EQ(r.mass, l.mass);
      EXPECT_EQ(r.com, s * l.com);
      EXPECT_TRUE(r.inertia_com.isApprox(s * l.inertia_com * s, 1e-15)) << t;
    }
    // Hind legs are not mirrored in x (as in MIT's model).
    EXPECT_EQ(m.links[1 + t].inertia.inertia_com, m.links[7 + t].inertia.inertia_com);
  }
  // Left ab/ad link: CAD link + hip rotor at (0, 0.04, 0); products of inertia kept.
  const LinkInertia& abad = m.links[4].inertia;
  EXPECT_NEAR(abad.mass, 0.595, 1e-12);
  EXPECT_NEAR(abad.com.y(), (0.54 * 0.036 + 0.055 * 0.04) / 0.595, 1e-10);
  EXPECT_NEAR(abad.inertia_com(0, 1), 58e-6, 1e-12);
  // Left thigh COM is inboard (MIT's hip frame is rotated by pi about z).
  EXPECT_LT(m.links[5].inertia.com.y(), 0.0);
  // The trunk carries the four ab/ad rotors and keeps its COM at the origin.
  EXPECT_NEAR(m.links[0].inertia.mass, 3.52, 1e-12);
  EXPECT_LT(m.links[0].inertia.com.norm(), 1e-12);
  // The CAD hip-link inertia of MiniCheetah.h is rejected: it violates the triangle inequality.
  Eigen::Matrix3d cad;
  cad << 1983, 245, 13, 245, 2103, 1.5, 13, 1.5, 408;
  EXPECT_TRUE(Contains(InertiaProblem(cad * 1e-6), "triangle inequality"));
  // The thigh inertia in the URDF minus the lumped knee rotor (at the hip axis) is the fixed
  // hip-link inertia: principal moments 443.42, 1826.35, 2259.76 (x 1e-6, README.md).
  const LinkInertia& th = m.links[5].inertia;
  const Eigen::Vector3d cad_com(0, -0.016, -0.02);
  auto shift = [](double mass, const Eigen::Vector3d& d) {
    return Eigen::Matrix3d(mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  const Eigen::Matrix3d rotor = Eigen::Vector3d(33e-6, 63e-6, 33e-6).asDiagonal();
  const Eigen::Matrix3d about_hip = th.inertia_com + shift(th.mass, th.com);
  const Eigen::Matrix3d link = about_hip - rotor - shift(0.634, cad_com);
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(link).eigenvalues();
  EXPECT_NEAR(ev(0), 443.416e-6, 1e-9);
  EXPECT_NEAR(ev(1), 1826.35e-6, 1e-8);
  EXPECT_NEAR(ev(2), 2259.76e-6, 1e-8);
  EXPECT_NEAR(ev(0) + ev(1) - ev(2), 10e-6, 1e-9);  // the documented margin
}

// ---- malformed URDF ---------------------------------------------------------------------------

TEST(RobotLoader, MissingLinkNamesTheLink) {
  TempRobot r;
  RemoveElement(r.urdf(), "<link name=\"HL_shank\">", "</link>");
  RemoveElement(r.urdf(), "<joint name=\"HL_knee_joint\"", "</joint>");
  const std::string msg = r.LoadError();
  EXPECT_TRUE(Contains(msg, r.urdf_path() + ": link HL_shank: missing")) << msg;
}

TEST(RobotLoader, DanglingJointIsAnError) {
  TempRobot r;
  RemoveElement(r.urdf(), "<link name=\"FL_shank\">", "</link>");
  const std::string msg = r.LoadError();
  EXPECT_TRUE(Contains(msg, r.urdf_path())) << msg;
}

TEST(RobotLoader, NegativeMassNamesTheLink) {
  TempRobot r;
  ReplaceOnce(r.urdf(), "<mass value=\"0.064\"/>", "<mass value=\"-0.064\"/>");
  const std::string msg = r.LoadError();
  EXPECT_TRUE(Contains(msg, r.urdf_path() + ": link FR_shank: mass must be positive")) << msg;
}

TEST(RobotLoader, NonFiniteInertiaNamesTheLinkAndLine) {
  TempRobot r;
  ReplaceOnce(r.urdf(), "ixx=\"0.000245\"", "ixx=\"nan\"");
  const std::string msg = r.LoadError();
  EXPECT_TRUE(Contains(msg, r.urdf_path() + ": link FR_shank: <inertia> attribute ixx")) << msg;
  EXPECT_TRUE(Contains(msg, "(line ")) << msg;
  TempRobot r2;
  ReplaceOnce(r2.urdf(), "izz=\"0.04677072\"", "izz=\"inf\"");
  EXPECT_TRUE(Contains(r2.LoadError(), "link trunk: <inertia> attribute izz"));
}

TEST(RobotLoader, InvalidInertiaNamesTheLink) {
  TempRobot r;
  // The shank's 6 + 245 >= 248 becomes 6 + 245 < 300.
  ReplaceOnce(r.urdf(), "iyy=\"0.000248\"", "iyy=\"0.0003\"");
  const std::string msg = r.LoadError();
  EXPECT_TRUE(Contains(msg, "link FR_shank: inertia violates the triangle inequality")) << msg;
  TempRobot r2;
  ReplaceOnce(r2.urdf(), "izz=\"6e-06\"", "izz=\"-6e-06\"");
  EXPECT_TRUE(Contains(r2.LoadError(), "link FR_shank: inertia is not positive definite"));
}

TEST(RobotLoader, BadXmlNamesFileAndLine) {
  TempRobot r;
  ReplaceOnce(r.urdf(), "</link>", "</lnk>");
  const std::string msg = r.LoadError();
  EXPECT_EQ(msg.rfind(r.urdf_path() + ":", 0), 0u) << msg;
  EXPECT_TRUE(Contains(msg, "malformed XML")) << msg;
  TempRobot r2;
  r2.urdf() = r2.urdf().substr(0, r2.urdf().size() / 2);  // truncated file
  EXPECT_TRUE(Contains(r2.LoadError(), r2.urdf_path() + ":"));
  EXPECT_TRUE(Contains([] {
    try {
      LoadRobotModel("/nonexistent/dir");
    } catch (const common::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  }(), "/nonexistent/dir/mini_cheetah.urdf: cannot open file"));
}

TEST(RobotLoader, StructureChecks) {
  {
    TempRobot r;  // wrong hip axis (the +y convention would mirror the legs)
    ReplaceOnce(r.urdf(), "<axis xyz=\"0 -1 0\"/>", "<axis xyz=\"0 1 0\"/>");
    EXPECT_TRUE(Contains(r.LoadError(), "joint FR_hip_joint: axis must be"));
  }
  {
    TempRobot r;  // non-unit axis
    ReplaceOnce(r.urdf(), "<axis xyz=\"1 0 0\"/>", "<axis xyz=\"2 0 0\"/>");
    const std::string msg = r.LoadError();
    EXPECT_TRUE(Contains(msg, "joint FR_abad_joint: axis must be a unit vector")) << msg;
  }
  {
    TempRobot r;  // unordered limits
    ReplaceOnce(r.urdf(), "lower=\"0.0\" upper=\"2.8\"", "lower=\"2.8\" upper=\"0.0\"");
    EXPECT_TRUE(Contains(r.LoadError(), "joint FR_knee_joint: limits must be finite with lower"));
  }
  {
    TempRobot r;  // limits differing between legs
    ReplaceOnce(r.urdf(), "<limit lower=\"0.0\" upper=\"2.8\" effort=\"26\"",
                "<limit lower=\"0.0\" upper=\"2.7\" effort=\"26\"");
    EXPECT_TRUE(Contains(r.LoadError(), "joint FL_knee_joint: limits differ from FR_knee_joint"));
  }
  {
    TempRobot r;  // thigh with an x offset breaks the analytic IK's assumption
    ReplaceOnce(r.urdf(), "<origin xyz=\"0 0 -0.209\" rpy=\"0 0 0\"/>\n    <axis",
                "<origin xyz=\"0.01 0 -0.209\" rpy=\"0 0 0\"/>\n    <axis");
    EXPECT_TRUE(Contains(r.LoadError(), "joint FR_knee_joint: origin must lie along -z"));
  }
  {
    TempRobot r;  // an extra link
    ReplaceOnce(r.urdf(), "</robot>",
                "  <link name=\"extra\"/>\n  <joint name=\"extra_joint\" type=\"fixed\">"
                "<parent link=\"trunk\"/><child link=\"extra\"/></joint>\n</robot>");
    EXPECT_TRUE(Contains(r.LoadError(), "link extra: unexpected link"));
  }
  {
    TempRobot r;  // no foot sphere
    RemoveElement(r.urdf(), "<collision name=\"HR_foot\">", "</collision>");
    EXPECT_TRUE(Contains(r.LoadError(), "link HR_shank: missing collision sphere named 'HR_foot'"));
  }
  {
    TempRobot r;  // effort limit disagreeing with the YAML board clamp
    ReplaceOnce(r.yaml(), "torque_limit: 26.0", "torque_limit: 25.0");
    EXPECT_TRUE(Contains(r.LoadError(), "actuators.knee.torque_limit: must equal the URDF effort"));
  }
}

// ---- malformed YAML ---------------------------------------------------------------------------

TEST(RobotLoader, YamlUnknownKey) {
  TempRobot r;
  r.yaml() += "extra_key: 1\n";
  EXPECT_TRUE(Contains(r.LoadError(), r.yaml_path() + ": extra_key: unknown key"));
  TempRobot r2;
  ReplaceOnce(r2.yaml(), "  kt: 0.05", "  kt: 0.05\n  k_t: 0.05");
  EXPECT_TRUE(Contains(r2.LoadError(), r2.yaml_path() + ": motor.k_t: unknown key"));
}

TEST(RobotLoader, YamlMissingKey) {
  TempRobot r;
  ReplaceOnce(r.yaml(), "    damping: 0.01       # N m s / rad\n", "");
  const std::string msg = r.LoadError();
  EXPECT_TRUE(Contains(msg, r.yaml_path() + ": actuators.abad.damping: missing key")) << msg;
}

TEST(RobotLoader, YamlWrongType) {
  TempRobot r;
  ReplaceOnce(r.yaml(), "gear_ratio: 9.33", "gear_ratio: nine");
  const std::string msg = r.LoadError();
  EXPECT_TRUE(Contains(msg, r.yaml_path() +
                                ": actuators.knee.gear_ratio: expected a finite number, got 'nine'"))
      << msg;
  TempRobot r2;
  ReplaceOnce(r2.yaml(), "nominal_joint_angles: [0.0, -1.45, 2.65]", "nominal_joint_angles: 0.0");
  EXPECT_TRUE(Contains(r2.LoadError(), "nominal_joint_angles: expected a sequence of numbers"));
}

TEST(RobotLoader, YamlNaN) {
  TempRobot r;
  ReplaceOnce(r.yaml(), "kt: 0.05", "kt: .nan");
  const std::string msg = r.LoadError();
  EXPECT_TRUE(Contains(msg, r.yaml_path() + ": motor.kt: expected a finite number")) << msg;
}

TEST(RobotLoader, YamlRanges) {
  TempRobot r;
  ReplaceOnce(r.yaml(), "knee: [0.0, 2.356194490192345]", "knee: [0.0, 3.0]");
  EXPECT_TRUE(Contains(r.LoadError(), "optimizer_joint_limits.knee: expected [lower, upper]"));
  TempRobot r2;
  ReplaceOnce(r2.yaml(), "resistance: 0.173", "resistance: -0.173");
  EXPECT_TRUE(Contains(r2.LoadError(), "motor.resistance: expected a positive number"));
}

// ---- round trip -------------------------------------------------------------------------------

std::string G(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}
std::string G3(const Eigen::Vector3d& v) { return G(v.x()) + " " + G(v.y()) + " " + G(v.z()); }

// Writes a model back out as URDF + YAML from its fields alone (no text copied from the input).
void WriteModel(const RobotModel& m, const std::string& urdf_path, const std::string& yaml_path) {
  std::ofstream u(urdf_path);
  u << "<?xml version=\"1.0\"?>\n<robot name=\"" << m.name << "\">\n";
  for (int i = 0; i < kNumLinks; ++i) {
    const Link& l = m.links[i];
    const Eigen::Matrix3d& in = l.inertia.inertia_com;
    u << "<link name=\"" << l.name << "\"><inertial><origin xyz=\"" << G3(l.inertia.com)
      << "\" rpy=\"0 0 0\"/><mass value=\"" << G(l.inertia.mass) << "\"/><inertia ixx=\""
      << G(in(0, 0)) << "\" ixy=\"" << G(in(0, 1)) << "\" ixz=\"" << G(in(0, 2)) << "\" iyy=\""
      << G(in(1, 1)) << "\" iyz=\"" << G(in(1, 2)) << "\" izz=\"" << G(in(2, 2))
      << "\"/></inertial>\n";
    if (i == 0) {
      u << "<collision name=\"trunk_box\"><geometry><box size=\"" << G3(m.contact.trunk_box)
        << "\"/></geometry></collision>\n";
    }
    const int leg = (i - 1) / 3, t = (i - 1) % 3;
    if (i > 0 && t == 1) {
      u << "<collision name=\"" << kLegs[leg] << "_knee\"><origin xyz=\""
        << G3(m.legs.knee_in_hip[leg]) << "\"/><geometry><sphere radius=\""
        << G(m.contact.knee_radius) << "\"/></geometry></collision>\n";
    }
    if (i > 0 && t == 2) {
      u << "<collision name=\"" << kLegs[leg] << "_foot\"><origin xyz=\""
        << G3(m.legs.foot_in_knee[leg]) << "\"/><geometry><sphere radius=\""
        << G(m.contact.foot_radius) << "\"/></geometry></collision>\n";
    }
    u << "</link>\n";
    if (i > 0) {
      const JointTypeParams& p = m.joint_types[t];
      u << "<joint name=\"" << l.joint_name << "\" type=\"revolute\"><parent link=\""
        << m.links[l.parent].name << "\"/><child link=\"" << l.name << "\"/><origin xyz=\""
        << G3(l.joint_origin) << "\" rpy=\"0 0 0\"/><axis xyz=\"" << G3(l.joint_axis)
        << "\"/><limit lower=\"" << G(p.q_min) << "\" upper=\"" << G(p.q_max) << "\" effort=\""
        << G(p.torque_limit) << "\" velocity=\"" << G(p.velocity_limit) << "\"/></joint>\n";
    }
  }
  u << "</robot>\n";
  std::ofstream y(yaml_path);
  y << "gravity: " << G(m.gravity) << "\nmotor:\n  kt: " << G(m.motor.kt)
    << "\n  resistance: " << G(m.motor.resistance) << "\n  battery_voltage: "
    << G(m.motor.battery_voltage) << "\n  max_torque: " << G(m.motor.max_torque)
    << "\nactuators:\n";
  const char* const names[3] = {"abad", "hip", "knee"};
  for (int t = 0; t < 3; ++t) {
    const JointTypeParams& p = m.joint_types[t];
    y << "  " << names[t] << ":\n    gear_ratio: " << G(p.gear_ratio)
      << "\n    rotor_inertia: " << G(p.rotor_inertia) << "\n    torque_limit: "
      << G(p.torque_limit) << "\n    motor_torque_limit: " << G(p.motor_torque_limit)
      << "\n    damping: " << G(p.damping) << "\n    dry_friction: " << G(p.dry_friction) << "\n";
  }
  const Eigen::Vector3d q = m.nominal_q.segment<3>(3);  // FL
  y << "nominal_joint_angles: [" << G(q(0)) << ", " << G(q(1)) << ", " << G(q(2)) << "]\n";
  const Eigen::Vector3d h = m.srbm_hip_in_body[1];  // FL
  y << "srbm_hip_front_left: [" << G(h(0)) << ", " << G(h(1)) << ", " << G(h(2)) << "]\n";
  y << "optimizer_joint_limits:\n";
  for (int t = 0; t < 3; ++t) {
    y << "  " << names[t] << ": [" << G(m.nlp_q_min[t]) << ", " << G(m.nlp_q_max[t]) << "]\n";
  }
}

TEST(RobotLoader, UrdfYamlRoundTripPreservesEveryField) {
  const RobotModel a = LoadRobotModel(kRobotDir);
  TempRobot dir;
  WriteModel(a, dir.urdf_path(), dir.yaml_path());
  const RobotModel b = LoadRobotModel(dir.urdf_path(), dir.yaml_path());
  EXPECT_EQ(a.name, b.name);
  for (int i = 0; i < kNumLinks; ++i) {
    const Link &x = a.links[i], &y = b.links[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.joint_name, y.joint_name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.inertia.mass, y.inertia.mass);
    EXPECT_EQ(x.inertia.com, y.inertia.com);
    EXPECT_EQ(x.inertia.inertia_com, y.inertia.inertia_com) << x.name;
    EXPECT_EQ(x.joint_origin, y.joint_origin);
    EXPECT_EQ(x.joint_rotation, y.joint_rotation);
    EXPECT_EQ(x.joint_axis, y.joint_axis);
  }
  for (int t = 0; t < 3; ++t) {
    const JointTypeParams &x = a.joint_types[t], &y = b.joint_types[t];
    EXPECT_EQ(x.gear_ratio, y.gear_ratio);
    EXPECT_EQ(x.rotor_inertia, y.rotor_inertia);
    EXPECT_EQ(x.torque_limit, y.torque_limit);
    EXPECT_EQ(x.motor_torque_limit, y.motor_torque_limit);
    EXPECT_EQ(x.damping, y.damping);
    EXPECT_EQ(x.dry_friction, y.dry_friction);
    EXPECT_EQ(x.q_min, y.q_min);
    EXPECT_EQ(x.q_max, y.q_max);
    EXPECT_EQ(x.velocity_limit, y.velocity_limit);
    EXPECT_EQ(a.nlp_q_min[t], b.nlp_q_min[t]);
    EXPECT_EQ(a.nlp_q_max[t], b.nlp_q_max[t]);
  }
  EXPECT_EQ(a.motor.kt, b.motor.kt);
  EXPECT_EQ(a.motor.resistance, b.motor.resistance);
  EXPECT_EQ(a.motor.battery_voltage, b.motor.battery_voltage);
  EXPECT_EQ(a.motor.max_torque, b.motor.max_torque);
  EXPECT_EQ(a.contact.trunk_box, b.contact.trunk_box);
  EXPECT_EQ(a.contact.foot_radius, b.contact.foot_radius);
  EXPECT_EQ(a.contact.knee_radius, b.contact.knee_radius);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_EQ(a.legs.abad_in_body[leg], b.legs.abad_in_body[leg]);
    EXPECT_EQ(a.legs.hip_in_abad[leg], b.legs.hip_in_abad[leg]);
    EXPECT_EQ(a.legs.knee_in_hip[leg], b.legs.knee_in_hip[leg]);
    EXPECT_EQ(a.legs.foot_in_knee[leg], b.legs.foot_in_knee[leg]);
    EXPECT_EQ(a.srbm_hip_in_body[leg], b.srbm_hip_in_body[leg]);
  }
  EXPECT_EQ(a.nominal_q, b.nominal_q);
  EXPECT_EQ(a.gravity, b.gravity);
}

}  // namespace
}  // namespace landkit::plant
