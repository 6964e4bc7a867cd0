// Tests of plant/leg_kinematics.h on the loaded Mini Cheetah: the analytic Jacobian against
// central differences and automatic differentiation, FK/IK round trips, the out-of-reach status,
// knee/foot consistency, the sign convention, and FK against an independent chain built from
// urdfdom's joint poses.
#include "plant/leg_kinematics.h"

#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <unsupported/Eigen/AutoDiff>
#include <urdf_parser/urdf_parser.h>

#include "plant/robot_loader.h"
#include "toolkit/common/numdiff.h"

namespace landkit::plant {
namespace {

const std::string kRobotDir = LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah";
const char* const kLegs[kNumLegs] = {"FR", "FL", "HR", "HL"};

class LegKinematics : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = new RobotModel(LoadRobotModel(kRobotDir)); }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  const LegGeometry& g() const { return model_->legs; }
  // Uniform sample of the optimizer's joint box, knee >= knee_min.
  Eigen::Vector3d RandomQ(std::mt19937& rng, double knee_min) const {
    Eigen::Vector3d q;
    for (int t = 0; t < 3; ++t) {
      const double lo = t == 2 ? std::max(knee_min, model_->nlp_q_min[t]) : model_->nlp_q_min[t];
      q(t) = std::uniform_real_distribution<double>(lo, model_->nlp_q_max[t])(rng);
    }
    return q;
  }
  static RobotModel* model_;
};
RobotModel* LegKinematics::model_ = nullptr;

TEST_F(LegKinematics, JacobianMatchesCentralDifferences) {
  std::mt19937 rng(12345);
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const int leg = i % kNumLegs;
    // Wider than the optimizer box: any angle must work.
    std::uniform_real_distribution<double> any_angle(-M_PI, M_PI);
    const Eigen::Vector3d q(any_angle(rng), any_angle(rng), any_angle(rng));
    const Eigen::Matrix3d j = FootJacobianInBody<double>(g(), leg, q);
    const Eigen::MatrixXd jn = common::NumericalJacobian(
        [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
          return FootPositionInBody<double>(g(), leg, Eigen::Vector3d(x));
        },
        Eigen::VectorXd(q));
    worst = std::max(worst, (j - jn).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-8);  // central differences at h = 1e-6 on a 0.4 m chain: ~1e-10
}

TEST_F(LegKinematics, TemplatedOnAutoDiffAndMatchesAnalyticJacobian) {
  using Ad = Eigen::AutoDiffScalar<Eigen::Vector3d>;
  std::mt19937 rng(7);
  for (int i = 0; i < 50; ++i) {
    const int leg = i % kNumLegs;
    const Eigen::Vector3d q = RandomQ(rng, 0.0);
    Vec3<Ad> qa;
    for (int k = 0; k < 3; ++k) qa(k) = Ad(q(k), 3, k);
    const Vec3<Ad> p = FootPositionInBody<Ad>(g(), leg, qa);
    Eigen::Matrix3d jad;
    for (int r = 0; r < 3; ++r) jad.row(r) = p(r).derivatives().transpose();
    const Eigen::Matrix3d j = FootJacobianInBody<double>(g(), leg, q);
    EXPECT_LT((jad - j).cwiseAbs().maxCoeff(), 1e-14);
    // The Jacobian itself instantiates on the AD type too.
    const Mat3<Ad> jj = FootJacobianInBody<Ad>(g(), leg, qa);
    EXPECT_NEAR(jj(0, 1).value(), j(0, 1), 1e-15);
  }
}

TEST_F(LegKinematics, ForwardInverseRoundTripOverOptimizerRange) {
  std::mt19937 rng(2024);
  int compared = 0, other_branch = 0;
  double worst_q = 0.0, worst_p = 0.0;
  for (int i = 0; i < 4000; ++i) {
    const int leg = i % kNumLegs;
    const Eigen::Vector3d q = RandomQ(rng, 0.05);
    const Eigen::Vector3d p = FootPositionInBody<double>(g(), leg, q);
    const IkResult ik = FootInverseKinematics(g(), leg, p);
    ASSERT_EQ(ik.status, IkStatus::kOk) << q.transpose();
    // Every IK answer reaches the target.
    worst_p = std::max(worst_p, (FootPositionInBody<double>(g(), leg, ik.q) - p).norm());
    // The IK picks the branch with the foot below the hip in the leg plane; with hip angles
    // up to +-pi/2 some samples have the foot above the hip (the other ab/ad branch).
    const double sagittal_z = -0.209 * std::cos(q(1)) - 0.195 * std::cos(q(1) + q(2));
    if (sagittal_z > -0.01) {
      ++other_branch;
      continue;
    }
    ++compared;
    worst_q = std::max(worst_q, (ik.q - q).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_q, 1e-9);
  EXPECT_LT(worst_p, 1e-12);
  EXPECT_GT(compared, 3000);  // the skipped branch is a minority of the box
  RecordProperty("other_branch", other_branch);
}

TEST_F(LegKinematics, OutOfReachTargets) {
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Eigen::Vector3d hip = g().abad_in_body[leg] + g().hip_in_abad[leg];
    const double d = g().hip_in_abad[leg].y() + g().foot_in_knee[leg].y();
    // Far below the hip: beyond l1 + l2 = 0.404 m.
    const Eigen::Vector3d far = g().abad_in_body[leg] + Eigen::Vector3d(0.1, d, -1.0);
    const IkResult ik = FootInverseKinematics(g(), leg, far);
    EXPECT_EQ(ik.status, IkStatus::kOutOfReach);
    ASSERT_TRUE(ik.q.allFinite());
    // Best effort: the stretched leg, pointing along the same sagittal direction.
    EXPECT_NEAR(ik.q(2), 0.0, 1e-9);
    const Eigen::Vector3d reach = FootPositionInBody<double>(g(), leg, ik.q);
    const Eigen::Vector3d r = reach - g().abad_in_body[leg];
    EXPECT_NEAR(std::hypot(r.x(), std::sqrt(r.y() * r.y() + r.z() * r.z() - d * d)), 0.404, 1e-9);
    const Eigen::Vector3d rt = far - g().abad_in_body[leg];
    const double zr_target = -std::sqrt(rt.y() * rt.y() + rt.z() * rt.z() - d * d);
    const double zr_reach = -std::sqrt(r.y() * r.y() + r.z() * r.z() - d * d);
    EXPECT_NEAR(std::atan2(r.x(), -zr_reach), std::atan2(rt.x(), -zr_target), 1e-9);
    // Inside the ab/ad offset cylinder (closer to the ab/ad axis than |d|): unreachable.
    const IkResult inner =
        FootInverseKinematics(g(), leg, g().abad_in_body[leg] + Eigen::Vector3d(0, 0.01, 0.0));
    EXPECT_EQ(inner.status, IkStatus::kOutOfReach);
    EXPECT_TRUE(inner.q.allFinite());
    // Too close to the hip for the folded leg (|l1 - l2| = 0.014 m).
    const IkResult close = FootInverseKinematics(g(), leg, hip + Eigen::Vector3d(0, g().foot_in_knee[leg].y(), -0.005));
    EXPECT_EQ(close.status, IkStatus::kOutOfReach);
    EXPECT_TRUE(close.q.allFinite());
  }
}

TEST_F(LegKinematics, KneeConsistentWithFootChain) {
  std::mt19937 rng(99);
  for (int i = 0; i < 400; ++i) {
    const int leg = i % kNumLegs;
    const Eigen::Vector3d q = RandomQ(rng, 0.0);
    const Eigen::Vector3d knee = KneePositionInBody<double>(g(), leg, q);
    const Eigen::Vector3d foot = FootPositionInBody<double>(g(), leg, q);
    const Eigen::Vector3d hip =
        g().abad_in_body[leg] + RotX(q(0)) * g().hip_in_abad[leg];
    EXPECT_NEAR((knee - hip).norm(), g().knee_in_hip[leg].norm(), 1e-12);
    EXPECT_NEAR((foot - knee).norm(), g().foot_in_knee[leg].norm(), 1e-12);
    // Foot = knee + R(shank) f with the shank frame turned by hip + knee about -y.
    const Eigen::Vector3d expect =
        knee + RotX(q(0)) * RotY(-(q(1) + q(2))) * g().foot_in_knee[leg];
    EXPECT_LT((foot - expect).norm(), 1e-14);
    // Changing the knee angle does not move the knee.
    const Eigen::Vector3d q2(q(0), q(1), q(2) + 0.3);
    EXPECT_LT((KneePositionInBody<double>(g(), leg, q2) - knee).norm(), 1e-15);
  }
}

TEST_F(LegKinematics, SignConventionMatchesMit) {
  // MIT's LegController FK: x = l2 sin(q1) + l3 sin(q1 + q2) relative to the hip (sagittal).
  // Crouch (0, -0.8, 1.6): knee behind the hip, foot under the hip within 2 cm.
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Eigen::Vector3d q(0.0, -0.8, 1.6);
    const Eigen::Vector3d hip = g().abad_in_body[leg] + g().hip_in_abad[leg];
    const Eigen::Vector3d knee = KneePositionInBody<double>(g(), leg, q);
    const Eigen::Vector3d foot = FootPositionInBody<double>(g(), leg, q);
    EXPECT_NEAR(knee.x() - hip.x(), 0.209 * std::sin(-0.8), 1e-12);
    EXPECT_NEAR(foot.x() - hip.x(), 0.209 * std::sin(-0.8) + 0.195 * std::sin(0.8), 1e-12);
    EXPECT_LT(std::abs(foot.x() - hip.x()), 0.02);
    EXPECT_NEAR(foot.z(), -0.209 * std::cos(0.8) - 0.195 * std::cos(0.8), 1e-12);
    // Foot y: (l1 + l4) * side (MIT), i.e. 0.066 m outboard of the ab/ad axis.
    EXPECT_NEAR(foot.y() - g().abad_in_body[leg].y(), SideSign(leg) * 0.066, 1e-12);
    // Positive ab/ad turns about +x: a foot below the hip swings toward +y (left) on every leg.
    const Eigen::Vector3d qa(0.2, -0.8, 1.6);
    EXPECT_GT(FootPositionInBody<double>(g(), leg, qa).y(), foot.y());
  }
}

// An independent chain: urdfdom's joint poses and axes composed as homogeneous transforms.
TEST_F(LegKinematics, ForwardKinematicsMatchesUrdfChain) {
  const urdf::ModelInterfaceSharedPtr urdf =
      urdf::parseURDFFile(kRobotDir + "/mini_cheetah.urdf");
  ASSERT_TRUE(urdf);
  auto pose = [](const urdf::Pose& p) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                     .toRotationMatrix();
    t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    return t;
  };
  std::mt19937 rng(31);
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const int leg = i % kNumLegs;
    const Eigen::Vector3d q = RandomQ(rng, 0.0);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    const char* const joints[3] = {"_abad_joint", "_hip_joint", "_knee_joint"};
    for (int k = 0; k < 3; ++k) {
      const auto j = urdf->getJoint(std::string(kLegs[leg]) + joints[k]);
      ASSERT_TRUE(j);
      const Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
      t = t * pose(j->parent_to_joint_origin_transform) *
          Eigen::Isometry3d(Eigen::AngleAxisd(q(k), axis));
    }
    const auto shank = urdf->getLink(std::string(kLegs[leg]) + "_shank");
    ASSERT_TRUE(shank);
    Eigen::Vector3d foot_local = Eigen::Vector3d::Constant(NAN);
    for (const auto& c : shank->collision_array) {
      if (c->name == std::string(kLegs[leg]) + "_foot") {
        foot_local = Eigen::Vector3d(c->origin.position.x, c->origin.position.y, c->origin.position.z);
      }
    }
    const Eigen::Vector3d expect = t * foot_local;
    worst = std::max(worst, (FootPositionInBody<double>(g(), leg, q) - expect).norm());
  }
  EXPECT_LT(worst, 1e-14);
}

}  // namespace
}  // namespace landkit::plant
