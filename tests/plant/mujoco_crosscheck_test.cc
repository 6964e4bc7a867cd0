// Cross-check of the multibody dynamics against MuJoCo (libmujoco-dev 2.2.2) loading the same
// URDF: mass matrix (mj_fullM) and bias forces (qfrc_bias = C(q, v) v + g) at random states.
//
// How MuJoCo is given the robot: the repository URDF with a dummy `world` link and a
// `floating` joint to the trunk inserted (without them MuJoCo fuses the root link into the world
// and drops its mass), and a <mujoco><compiler> element that keeps the link inertias as they
// are (balanceinertia false), keeps every body (fusestatic false) and ignores visuals. The
// reflected rotor inertias are set as dof_armature after loading, the URDF cannot hold them.
//
// Conventions converted here: MuJoCo's free joint has qpos [p_W, quat (w, x, y, z)] and qvel
// [pdot_W, omega_B]; ours is v = [v_B, omega_B, qdot] with pdot_W = R v_B (multibody.h). With
// v_ours = T v_mj, T = diag(R^T, I, I):  M_mj = T^T M T,  b_mj = T^T (b + M Tdot v_mj), where
// Tdot v_mj = [-omega_B x v_B; 0; 0]. Joint dofs are matched by joint name.
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "plant/multibody.h"
#include "plant/robot_loader.h"
#include "plant/rotation.h"
#include "tests/plant/dynamics_test_util.h"
#include "toolkit/common/text_file.h"

namespace landkit::plant {
namespace {

using DynMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The URDF with the floating base and the compiler options MuJoCo needs, written to a temp file.
std::string WriteMujocoUrdf(const std::string& urdf_path) {
  std::string text = common::TryReadText(urdf_path).value_or(std::string());
  const std::string tag = "<robot name=\"mini_cheetah\">";
  const size_t at = text.find(tag);
  if (at == std::string::npos) return "";
  const std::string extra =
      "\n  <mujoco><compiler discardvisual=\"true\" balanceinertia=\"false\" "
      "fusestatic=\"false\"/></mujoco>\n"
      "  <link name=\"world\"/>\n"
      "  <joint name=\"floating_base\" type=\"floating\">\n"
      "    <parent link=\"world\"/>\n    <child link=\"trunk\"/>\n  </joint>\n";
  text.insert(at + tag.size(), extra);
  // One file per process: ctest runs this executable's tests as parallel processes, and a
  // shared name let one test read the file while another was rewriting it (an empty document).
  const std::string out = ::testing::TempDir() + "/landkit_mujoco_crosscheck_" +
                          std::to_string(::getpid()) + ".urdf";
  std::ofstream(out) << text;
  return out;
}

class MujocoCrosscheckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = LoadRobotModel(testing::RobotDir());
    const std::string path = WriteMujocoUrdf(testing::RobotDir() + "/mini_cheetah.urdf");
    ASSERT_FALSE(path.empty()) << "URDF has no <robot name=\"mini_cheetah\"> tag";
    char err[1000] = "";
    m_ = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
    ASSERT_NE(m_, nullptr) << "MuJoCo failed to load the URDF: " << err;
    d_ = mj_makeData(m_);
    ASSERT_EQ(m_->nv, kNv);
    ASSERT_EQ(m_->nq, kNv + 1);
    ASSERT_EQ(m_->jnt_type[0], mjJNT_FREE);
    for (int j = 0; j < kNumJoints; ++j) {
      const std::string& name = model_.links[j + 1].joint_name;
      const int id = mj_name2id(m_, mjOBJ_JOINT, name.c_str());
      ASSERT_GE(id, 0) << "joint " << name << " missing in MuJoCo";
      dof_[j] = m_->jnt_dofadr[id];
      qpos_[j] = m_->jnt_qposadr[id];
      m_->dof_armature[dof_[j]] = model_.Joint(j).ReflectedInertia();
      m_->dof_damping[dof_[j]] = 0.0;
    }
    m_->opt.gravity[0] = 0.0;
    m_->opt.gravity[1] = 0.0;
    m_->opt.gravity[2] = -model_.gravity;
  }
  void TearDown() override {
    if (d_ != nullptr) mj_deleteData(d_);
    if (m_ != nullptr) mj_deleteModel(m_);
  }

  RobotModel model_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::array<int, kNumJoints> dof_{}, qpos_{};
};

TEST_F(MujocoCrosscheckTest, TotalMassMatches) {
  double mass = 0.0;
  for (int b = 0; b < m_->nbody; ++b) mass += m_->body_mass[b];
  EXPECT_NEAR(mass, model_.TotalMass(), 1e-12);
}

TEST_F(MujocoCrosscheckTest, MassMatrixAndBiasMatchAtRandomStates) {
  RobotData data(model_);
  std::mt19937_64 rng(31);
  double worst_m = 0.0, worst_b = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const MultibodyState s = testing::RandomState(model_, rng, 2.0, 10.0);
    const Eigen::Matrix3d r = RotationWB(s);
    const Eigen::Quaterniond qn = s.quat_WB.normalized();
    // MuJoCo state.
    for (int i = 0; i < 3; ++i) d_->qpos[i] = s.p_W(i);
    d_->qpos[3] = qn.w();
    d_->qpos[4] = qn.x();
    d_->qpos[5] = qn.y();
    d_->qpos[6] = qn.z();
    const Eigen::Vector3d v_w = r * s.v.head<3>();
    for (int i = 0; i < 3; ++i) {
      d_->qvel[i] = v_w(i);
      d_->qvel[3 + i] = s.v(3 + i);
    }
    for (int j = 0; j < kNumJoints; ++j) {
      d_->qpos[qpos_[j]] = s.q(j);
      d_->qvel[dof_[j]] = s.v(6 + j);
    }
    mj_forward(m_, d_);
    DynMatrix m_mj_raw(kNv, kNv);
    mj_fullM(m_, m_mj_raw.data(), d_->qM);
    // Permutation ours -> MuJoCo dof index.
    std::array<int, kNv> perm{};
    for (int i = 0; i < 6; ++i) perm[i] = i;
    for (int j = 0; j < kNumJoints; ++j) perm[6 + j] = dof_[j];
    MassMatrixType m_mj;
    VelocityVector b_mj;
    for (int i = 0; i < kNv; ++i) {
      b_mj(i) = d_->qfrc_bias[perm[i]];
      for (int k = 0; k < kNv; ++k) m_mj(i, k) = m_mj_raw(perm[i], perm[k]);
    }
    // Ours, converted to MuJoCo's velocity coordinates.
    ForwardKinematics(model_, data, s);
    const MassMatrixType m = MassMatrix(model_, data);
    const VelocityVector b = BiasForces(model_, data);
    MassMatrixType t = MassMatrixType::Identity();
    t.topLeftCorner<3, 3>() = r.transpose();
    VelocityVector tdot_v = VelocityVector::Zero();
    tdot_v.head<3>() = -s.v.segment<3>(3).cross(s.v.head<3>());
    const MassMatrixType m_ours = t.transpose() * m * t;
    const VelocityVector b_ours = t.transpose() * (b + m * tdot_v);
    const double em = (m_ours - m_mj).cwiseAbs().maxCoeff() / m_mj.cwiseAbs().maxCoeff();
    const double eb = (b_ours - b_mj).cwiseAbs().maxCoeff() / b_mj.cwiseAbs().maxCoeff();
    worst_m = std::max(worst_m, em);
    worst_b = std::max(worst_b, eb);
    EXPECT_LT(em, 1e-9) << "trial " << trial;
    EXPECT_LT(eb, 1e-9) << "trial " << trial << "\nours " << b_ours.transpose() << "\nmujoco "
                        << b_mj.transpose();
  }
  std::printf("max relative difference vs MuJoCo over 200 states: M %.3g, bias %.3g\n", worst_m,
              worst_b);
}

}  // namespace
}  // namespace landkit::plant
