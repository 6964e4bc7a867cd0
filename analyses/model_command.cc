#include "analyses/model_command.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <system_error>

#include "analyses/commands.h"
#include "plant/robot_loader.h"
#include "plant/srbm_params.h"
#include "toolkit/common/csv_writer.h"

namespace landkit::analyses {
namespace {

constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";
constexpr const char* kLegNames[plant::kNumLegs] = {"FR", "FL", "HR", "HL"};
constexpr const char* kJointTypeNames[plant::kJointsPerLeg] = {"abad", "hip", "knee"};

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json Mat(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

// Fixed-width human-readable numbers for the stdout summary (files carry full precision).
std::string Num(double v, const char* fmt = "%10.5g") {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

std::string Triple(const Eigen::Vector3d& v) {
  return "(" + Num(v.x(), "%+.4f") + ", " + Num(v.y(), "%+.4f") + ", " + Num(v.z(), "%+.4f") + ")";
}

void PrintSummary(std::ostream& os, const plant::RobotModel& model, const plant::SrbmParams& srbm,
                  const Eigen::Vector3d& com_offset) {
  os << "robot " << model.name << "\n"
     << "  urdf       " << model.urdf_path << "\n"
     << "  actuators  " << model.actuator_path << "\n"
     << "total mass " << Num(model.TotalMass(), "%.4f") << " kg (" << plant::kNumLinks
     << " bodies; rotor masses lumped into the links that carry them)\n\n";

  os << "bodies (mass kg, COM m in the link frame)\n";
  for (const plant::Link& l : model.links) {
    char line[160];
    std::snprintf(line, sizeof(line), "  %-22s %8.4f  ", l.name.c_str(), l.inertia.mass);
    os << line << Triple(l.inertia.com) << "\n";
  }

  os << "\nSRBM (whole robot frozen at the nominal pose)\n"
     << "  nominal q per leg (abad, hip, knee) rad: (" << Num(model.nominal_q(0), "%.4f") << ", "
     << Num(model.nominal_q(1), "%.4f") << ", " << Num(model.nominal_q(2), "%.4f") << ")\n"
     << "  mass " << Num(srbm.mass, "%.4f") << " kg\n"
     << "  composite inertia about the COM, body axes, kg m^2:\n";
  // Fixed point: products of inertia at round-off level (1e-20) print as zero here; model.json
  // keeps full precision.
  for (int r = 0; r < 3; ++r)
    os << "    [" << Num(srbm.inertia_B(r, 0), "%+.6f") << " " << Num(srbm.inertia_B(r, 1), "%+.6f")
       << " " << Num(srbm.inertia_B(r, 2), "%+.6f") << "]\n";
  os << "  whole-robot COM - trunk origin (neglected by the SRBM) m: " << Triple(com_offset) << "\n";

  os << "\nhips in the body frame, m\n"
     << "  leg  URDF ab/ad joint              SRBM hip (kinematic box)\n";
  for (int i = 0; i < plant::kNumLegs; ++i)
    os << "  " << kLegNames[i] << "   " << Triple(model.legs.abad_in_body[i]) << "  "
       << Triple(srbm.hip_in_body[i]) << "\n";

  os << "\njoints (same for the four legs)\n"
     << "  type  gear  reflected   board    motor x gear  URDF range [rad]    optimizer range\n"
     << "        ratio inertia     clamp    limit [N m]                          [rad]\n"
     << "              [kg m^2]    [N m]\n";
  for (int j = 0; j < plant::kJointsPerLeg; ++j) {
    const plant::JointTypeParams& p = model.joint_types[j];
    char line[200];
    std::snprintf(line, sizeof(line),
                  "  %-5s %5.2f %10.4g %7.2f %10.2f      [%+.3f, %+.3f]   [%+.3f, %+.3f]\n",
                  kJointTypeNames[j], p.gear_ratio, p.ReflectedInertia(), p.torque_limit,
                  model.motor.max_torque * p.gear_ratio, p.q_min, p.q_max, model.nlp_q_min[j],
                  model.nlp_q_max[j]);
    os << line;
  }
  os << "  rotor inertia (own axis) kg m^2: " << Num(model.joint_types[0].rotor_inertia, "%.4g")
     << ", " << Num(model.joint_types[1].rotor_inertia, "%.4g") << ", "
     << Num(model.joint_types[2].rotor_inertia, "%.4g") << "\n"
     << "  motor: K_t " << Num(model.motor.kt, "%.4g") << " N m/A, R "
     << Num(model.motor.resistance, "%.4g") << " ohm, battery "
     << Num(model.motor.battery_voltage, "%.4g") << " V, torque limit "
     << Num(model.motor.max_torque, "%.4g") << " N m (motor side)\n";
}

void WriteBodiesCsv(const std::filesystem::path& path, const plant::RobotModel& model) {
  common::CsvWriter csv(path,
                        {"index", "body", "parent", "joint", "mass", "com_x", "com_y", "com_z",
                         "ixx", "iyy", "izz", "ixy", "ixz", "iyz"});
  for (int i = 0; i < plant::kNumLinks; ++i) {
    const plant::Link& l = model.links[i];
    const Eigen::Matrix3d& in = l.inertia.inertia_com;
    const std::string parent = l.parent >= 0 ? model.links[l.parent].name : std::string();
    csv.WriteRow(std::vector<common::CsvCell>{
        std::int64_t{i}, l.name, parent, l.joint_name, l.inertia.mass, l.inertia.com.x(),
        l.inertia.com.y(), l.inertia.com.z(), in(0, 0), in(1, 1), in(2, 2), in(0, 1), in(0, 2),
        in(1, 2)});
  }
  csv.Close();
}

}  // namespace

nlohmann::json ModelToJson(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                           const Eigen::Vector3d& srbm_com_offset_B) {
  nlohmann::json j;
  j["name"] = model.name;
  j["urdf_path"] = model.urdf_path;
  j["actuator_path"] = model.actuator_path;
  j["gravity"] = model.gravity;
  j["total_mass"] = model.TotalMass();
  nlohmann::json bodies = nlohmann::json::array();
  for (const plant::Link& l : model.links) {
    bodies.push_back({{"name", l.name},
                      {"parent", l.parent >= 0 ? nlohmann::json(model.links[l.parent].name)
                                               : nlohmann::json(nullptr)},
                      {"joint", l.joint_name},
                      {"mass", l.inertia.mass},
                      {"com", Vec(l.inertia.com)},
                      {"inertia_com", Mat(l.inertia.inertia_com)},
                      {"joint_origin", Vec(l.joint_origin)},
                      {"joint_axis", Vec(l.joint_axis)}});
  }
  j["bodies"] = bodies;
  nlohmann::json hips = nlohmann::json::object();
  for (int i = 0; i < plant::kNumLegs; ++i) hips[kLegNames[i]] = Vec(srbm.hip_in_body[i]);
  j["srbm"] = {{"mass", srbm.mass},
               {"inertia_B", Mat(srbm.inertia_B)},
               {"com_offset_B", Vec(srbm_com_offset_B)},
               {"hip_in_body", hips}};
  nlohmann::json q = nlohmann::json::array();
  for (int i = 0; i < plant::kNumJoints; ++i) q.push_back(model.nominal_q(i));
  j["nominal_q"] = q;
  nlohmann::json legs = nlohmann::json::array();
  for (int i = 0; i < plant::kNumLegs; ++i) {
    legs.push_back({{"name", kLegNames[i]},
                    {"side_sign", plant::SideSign(i)},
                    {"abad_in_body", Vec(model.legs.abad_in_body[i])},
                    {"hip_in_abad", Vec(model.legs.hip_in_abad[i])},
                    {"knee_in_hip", Vec(model.legs.knee_in_hip[i])},
                    {"foot_in_knee", Vec(model.legs.foot_in_knee[i])},
                    {"srbm_hip_in_body", Vec(model.srbm_hip_in_body[i])}});
  }
  j["legs"] = legs;
  nlohmann::json joints = nlohmann::json::array();
  for (int t = 0; t < plant::kJointsPerLeg; ++t) {
    const plant::JointTypeParams& p = model.joint_types[t];
    joints.push_back({{"type", kJointTypeNames[t]},
                      {"gear_ratio", p.gear_ratio},
                      {"rotor_inertia", p.rotor_inertia},
                      {"reflected_inertia", p.ReflectedInertia()},
                      {"torque_limit", p.torque_limit},
                      {"motor_torque_limit", p.motor_torque_limit},
                      {"motor_limit_times_gear", model.motor.max_torque * p.gear_ratio},
                      {"damping", p.damping},
                      {"dry_friction", p.dry_friction},
                      {"urdf_q_min", p.q_min},
                      {"urdf_q_max", p.q_max},
                      {"nlp_q_min", model.nlp_q_min[t]},
                      {"nlp_q_max", model.nlp_q_max[t]},
                      {"velocity_limit", p.velocity_limit}});
  }
  j["joint_types"] = joints;
  j["motor"] = {{"kt", model.motor.kt},
                {"resistance", model.motor.resistance},
                {"battery_voltage", model.motor.battery_voltage},
                {"max_torque", model.motor.max_torque}};
  j["contact"] = {{"trunk_box", Vec(model.contact.trunk_box)},
                  {"foot_radius", model.contact.foot_radius},
                  {"knee_radius", model.contact.knee_radius}};
  return j;
}

int RunModelCommand(const ModelCommandOptions& options, const CliSession& session) {
  RejectConfigFile("model", options.common);
  common::RunContext ctx = MakeRunContext("model", options.common, session);

  std::filesystem::path robot_dir;
  if (options.robot_dir.empty()) {
    robot_dir = ResolveDefaultDataPath(kDefaultRobotDir);
  } else {
    robot_dir = options.robot_dir;
    std::error_code ec;
    if (!std::filesystem::is_directory(robot_dir, ec))
      throw common::ConfigError("--robot", robot_dir.string(), "is not a directory");
  }

  const double t0 = ctx.ElapsedSeconds();
  const plant::RobotModel model = plant::LoadRobotModel(robot_dir.string());
  const plant::SrbmParams srbm = plant::MakeSrbmParams(model);
  const Eigen::Vector3d com_offset = plant::SrbmComOffset(model);
  ctx.AddTiming("load", ctx.ElapsedSeconds() - t0);

  PrintSummary(std::cout, model, srbm, com_offset);

  if (ctx.out_dir_explicit()) {
    const nlohmann::json model_json = ModelToJson(model, srbm, com_offset);
    const std::filesystem::path json_path = ctx.OutputPath("model.json");
    {
      std::ofstream out(json_path, std::ios::out | std::ios::trunc);
      out << model_json.dump(2) << "\n";
      out.close();
      if (!out) throw common::ConfigError(json_path.string(), "write", "writing the file failed");
    }
    WriteBodiesCsv(ctx.OutputPath("bodies.csv"), model);
    ctx.manifest().results = {{"total_mass", model.TotalMass()}, {"srbm_mass", srbm.mass}};
    const std::filesystem::path manifest = ctx.WriteManifestFile(
        {{"robot_dir", std::filesystem::absolute(robot_dir).lexically_normal().string()}});
    std::cout << "\nwrote " << json_path.string() << ", "
              << (ctx.out_dir() / "bodies.csv").string() << ", " << manifest.string() << "\n";
  }
  return common::kExitOk;
}

void RegisterModelCommand(CLI::App& app, CliSession& session) {
  auto options = std::make_shared<ModelCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "model", "print the robot model: masses, SRBM inertia, hips, joint and torque limits");
  sub->add_option("--robot", options->robot_dir,
                  "robot directory with mini_cheetah.urdf and robot.yaml (default: "
                  "data/robots/mini_cheetah in the current directory, else in the source tree)")
      ->type_name("DIR");
  AddCommonOptions(*sub, options->common);
  sub->callback([options, &session] { session.exit_code = RunModelCommand(*options, session); });
}

}  // namespace landkit::analyses
