// The landing NLP's formulation pieces: conditions, options and YAML, the initial state, the
// physical guess, Pack/Unpack, and the independent plan checker (against a hand-built feasible
// standing trajectory, hand-broken ones, and the NLP's own constraint values).
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "plant/leg_kinematics.h"
#include "plant/rotation.h"
#include "solvers/planning/initial_guess.h"
#include "solvers/planning/landing_nlp.h"
#include "solvers/planning/plan_checker.h"
#include "tests/common/enum_spelling_check.h"
#include "tests/solvers/planning/nlp_test_model.h"
#include "toolkit/common/error.h"
#include "toolkit/common/text_file.h"

namespace landkit::solvers {
namespace {

class LandingProblem : public ::testing::Test {
 protected:
  plant::RobotModel model_ = testing::MakeTestRobotModel();
  plant::SrbmParams srbm_ = testing::MakeTestSrbmParams(model_);
  LandingNlpOptions options_;
};

TEST(FallConditionTest, RejectsNonFiniteSingularAndRisingConditions) {
  FallCondition ok;
  EXPECT_NO_THROW(ValidateCondition(ok));
  FallCondition c = ok;
  c.omega_B.y() = NAN;
  EXPECT_THROW(ValidateCondition(c), common::ConfigError);
  c = ok;
  c.v_W.x() = INFINITY;
  EXPECT_THROW(ValidateCondition(c), common::ConfigError);
  c = ok;
  c.rpy.y() = M_PI / 2;
  EXPECT_THROW(ValidateCondition(c), common::ConfigError);
  c.rpy.y() = -1.6;
  EXPECT_THROW(ValidateCondition(c), common::ConfigError);
  c = ok;
  c.v_W.z() = 0.1;
  EXPECT_THROW(ValidateCondition(c), common::ConfigError);
  // Outside Table 1 but representable: accepted.
  c = ok;
  c.rpy = Eigen::Vector3d(1.2, 1.5, 3.0);
  c.v_W = Eigen::Vector3d(3.0, 0.0, -7.0);
  EXPECT_NO_THROW(ValidateCondition(c));
  c.v_W.z() = 0.0;
  EXPECT_NO_THROW(ValidateCondition(c));
}

TEST_F(LandingProblem, OptionsValidationExplainsBadValues) {
  EXPECT_NO_THROW(options_.Validate());
  LandingNlpOptions o = options_;
  o.dt[3] = -0.01;
  EXPECT_THROW(o.Validate(), common::ConfigError);
  o = options_;
  o.mu = 0.0;
  EXPECT_THROW(o.Validate(), common::ConfigError);
  o = options_;
  o.l_td = 0.5;  // > l_max
  EXPECT_THROW(o.Validate(), common::ConfigError);
  o = options_;
  o.box.z_min = -0.05;  // above z_max
  EXPECT_THROW(o.Validate(), common::ConfigError);
  EXPECT_THROW(LandingNlp(model_, srbm_, o), common::ConfigError);
}

TEST_F(LandingProblem, DefaultYamlMatchesTheBuiltInDefaults) {
  const LandingNlpOptions o = LoadLandingNlpOptions(LANDKIT_SOURCE_DIR "/data/nlp/default.yaml");
  EXPECT_EQ(o.dt, options_.dt);
  EXPECT_EQ(o.transcription, options_.transcription);
  EXPECT_EQ(o.kinematics, options_.kinematics);
  EXPECT_DOUBLE_EQ(o.mu, options_.mu);
  EXPECT_DOUBLE_EQ(o.l_td, options_.l_td);
  EXPECT_DOUBLE_EQ(o.box.b_max_x, options_.box.b_max_x);
  EXPECT_DOUBLE_EQ(o.box.b_max_y, options_.box.b_max_y);
  EXPECT_DOUBLE_EQ(o.box.y_outboard, options_.box.y_outboard);
  EXPECT_EQ(o.crouch_q, options_.crouch_q);
  EXPECT_EQ(o.knee_constraint, options_.knee_constraint);
  EXPECT_DOUBLE_EQ(o.knee_min_height, options_.knee_min_height);
  EXPECT_EQ(o.scale_forces, options_.scale_forces);
  EXPECT_DOUBLE_EQ(o.complementarity_eps, options_.complementarity_eps);
  EXPECT_DOUBLE_EQ(o.weight_omega_running, options_.weight_omega_running);
  EXPECT_DOUBLE_EQ(o.stage1_complementarity_eps, options_.stage1_complementarity_eps);
  EXPECT_EQ(o.objective, options_.objective);
  EXPECT_DOUBLE_EQ(o.weight_foot, options_.weight_foot);
  EXPECT_DOUBLE_EQ(o.foot_slope_front, options_.foot_slope_front);
  EXPECT_DOUBLE_EQ(o.foot_slope_hind, options_.foot_slope_hind);
  EXPECT_DOUBLE_EQ(o.weight_force_effort, options_.weight_force_effort);
  EXPECT_DOUBLE_EQ(o.weight_joint, options_.weight_joint);
  EXPECT_DOUBLE_EQ(o.weight_load_share, options_.weight_load_share);
  EXPECT_DOUBLE_EQ(o.force_effort_fz_share, options_.force_effort_fz_share);
  EXPECT_EQ(o.initial_feet, options_.initial_feet);
  EXPECT_EQ(o.free_initial_feet, options_.free_initial_feet);
  EXPECT_EQ(o.heading_frame, options_.heading_frame);
  EXPECT_EQ(o.heading_frame, options_.heading_frame);
}

TEST_F(LandingProblem, StrictYamlRejectsUnknownAndMissingKeys) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "landkit_nlp_yaml_test";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(LANDKIT_SOURCE_DIR "/data/nlp/box_hand_tuned.yaml", dir / "box_hand_tuned.yaml",
                             std::filesystem::copy_options::overwrite_existing);
  const std::string text = common::ReadText(LANDKIT_SOURCE_DIR "/data/nlp/default.yaml");
  {
    std::ofstream out(dir / "unknown.yaml");
    out << text << "\nbogus_key: 1\n";
  }
  try {
    LoadLandingNlpOptions((dir / "unknown.yaml").string());
    ADD_FAILURE() << "unknown key accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bogus_key"), std::string::npos) << e.what();
  }
  {
    std::string missing = text;
    const size_t pos = missing.find("\nmu:");
    ASSERT_NE(pos, std::string::npos);
    missing.erase(pos + 1, missing.find('\n', pos + 1) - pos);
    std::ofstream out(dir / "missing.yaml");
    out << missing;
  }
  try {
    LoadLandingNlpOptions((dir / "missing.yaml").string());
    ADD_FAILURE() << "missing key accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mu"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(dir / "bad_transcription.yaml");
    std::string bad = text;
    const size_t key = bad.find("\ntranscription:");
    ASSERT_NE(key, std::string::npos);
    bad.replace(key, bad.find('\n', key + 1) - key, "\ntranscription: rk45");
    out << bad;
  }
  EXPECT_THROW(LoadLandingNlpOptions((dir / "bad_transcription.yaml").string()), common::ConfigError);
  EXPECT_THROW(LoadBoxParams((dir / "does_not_exist.yaml").string()), common::ConfigError);
}

// Each bad value in a copy of default.yaml gives one ConfigError that names the file, the key
// and what is wrong (and, for an enum, the valid spellings).
TEST_F(LandingProblem, YamlErrorsNameTheFileTheKeyAndTheProblem) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "landkit_nlp_yaml_messages_test";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(LANDKIT_SOURCE_DIR "/data/nlp/box_hand_tuned.yaml",
                             dir / "box_hand_tuned.yaml",
                             std::filesystem::copy_options::overwrite_existing);
  std::ifstream in(LANDKIT_SOURCE_DIR "/data/nlp/default.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  struct Bad {
    std::string key, value;
    std::vector<std::string> expected;  // substrings of the message
  };
  const std::vector<Bad> cases = {
      {"transcription", "rk45", {"transcription", "'rk45'", "forward_euler, trapezoidal, trapezoidal_full"}},
      {"objective", "effort", {"objective", "'effort'", "terminal, regularized"}},
      {"initial_feet", "hips", {"initial_feet", "'hips'", "world_vertical, body_frame"}},
      {"guess_joint_angles", "zero", {"guess_joint_angles", "'zero'", "crouch, ik"}},
      {"mu", "abc", {"mu", "expected a finite number"}},
      {"kinematics", "maybe", {"kinematics", "expected true or false"}},
      {"crouch_q", "[0.0, 1.0]", {"crouch_q", "expected 3 numbers"}},
      {"dt", "0.02", {"dt", "expected a sequence of numbers"}},
      {"box", "no_such_box.yaml", {"no_such_box.yaml"}},
  };
  for (const Bad& bad : cases) {
    SCOPED_TRACE(bad.key);
    std::string edited = text;
    const size_t pos = edited.find("\n" + bad.key + ":");
    ASSERT_NE(pos, std::string::npos);
    size_t end = edited.find('\n', pos + 1);
    // dt spans two lines in default.yaml: drop its continuation too.
    if (bad.key == "dt") end = edited.find('\n', end + 1);
    edited.replace(pos, end - pos, "\n" + bad.key + ": " + bad.value);
    const std::string path = (dir / ("bad_" + bad.key + ".yaml")).string();
    {
      std::ofstream out(path);
      out << edited;
    }
    try {
      LoadLandingNlpOptions(path);
      ADD_FAILURE() << "accepted " << bad.key << ": " << bad.value;
    } catch (const common::ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(bad.key == "box" ? std::string("no_such_box.yaml") : path),
                std::string::npos)
          << msg;
      for (const std::string& sub : bad.expected) EXPECT_NE(msg.find(sub), std::string::npos) << msg;
    }
  }
  // The box file is strict too, and its errors name the box file.
  {
    std::ofstream out(dir / "box_extra.yaml");
    std::ifstream box_in(LANDKIT_SOURCE_DIR "/data/nlp/box_hand_tuned.yaml");
    out << box_in.rdbuf() << "\nwidth: 1.0\n";
  }
  try {
    LoadBoxParams((dir / "box_extra.yaml").string());
    ADD_FAILURE() << "unknown box key accepted";
  } catch (const common::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("box_extra.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("width"), std::string::npos) << msg;
    EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
  }
}

TEST(LandingNlpEnums, EverySpellingTableIsCompleteAndTheWrappersUseIt) {
  landkit::testing::ExpectCompleteSpellings(
      kTranscriptionNames, {Transcription::kForwardEuler, Transcription::kTrapezoidal,
                            Transcription::kTrapezoidalFull});
  landkit::testing::ExpectCompleteSpellings(kObjectiveNames,
                                            {Objective::kTerminal, Objective::kRegularized});
  landkit::testing::ExpectCompleteSpellings(
      kInitialFeetNames, {InitialFeet::kWorldVertical, InitialFeet::kBodyFrame});
  landkit::testing::ExpectCompleteSpellings(
      kGuessJointAnglesNames, {GuessJointAngles::kCrouch, GuessJointAngles::kInverseKinematics});
  EXPECT_STREQ(TranscriptionName(Transcription::kTrapezoidalFull), "trapezoidal_full");
  EXPECT_EQ(ParseTranscription("forward_euler"), Transcription::kForwardEuler);
  EXPECT_STREQ(ObjectiveName(Objective::kRegularized), "regularized");
  EXPECT_EQ(ParseObjective("terminal"), Objective::kTerminal);
  EXPECT_STREQ(InitialFeetName(InitialFeet::kBodyFrame), "body_frame");
  EXPECT_EQ(ParseInitialFeet("world_vertical"), InitialFeet::kWorldVertical);
  EXPECT_STREQ(GuessJointAnglesName(GuessJointAngles::kInverseKinematics), "ik");
  EXPECT_EQ(ParseGuessJointAngles("crouch"), GuessJointAngles::kCrouch);
  try {
    ParseTranscription("rk4");
    ADD_FAILURE() << "rk4 accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "transcription: 'rk4' is not one of forward_euler, trapezoidal, trapezoidal_full");
  }
}

// The bounds that depend on the condition are exactly the recorded rules: between two
// conditions only kinematic_box x / y rows (by the box widening) and initial variables (the
// fixed knot 0) change, and every box x row is +-(x_half + b_x) of the new condition.
TEST_F(LandingProblem, SetConditionChangesOnlyTheConditionDependentBounds) {
  LandingNlp nlp(model_, srbm_, options_);
  const NlpSizes sz = nlp.Sizes();
  auto bounds = [&] {
    std::vector<double> xl(sz.n), xu(sz.n), gl(sz.m), gu(sz.m);
    nlp.Bounds(xl, xu, gl, gu);
    return std::array<std::vector<double>, 4>{xl, xu, gl, gu};
  };
  FallCondition a;
  a.v_W = Eigen::Vector3d(0.3, -0.2, -3.0);
  nlp.SetCondition(a);
  const auto ba = bounds();
  FallCondition b;
  b.rpy = Eigen::Vector3d(0.3, -0.4, 0.7);
  b.omega_B = Eigen::Vector3d(0.2, 0.1, -0.3);
  b.v_W = Eigen::Vector3d(1.4, 1.1, -5.0);
  nlp.SetCondition(b);
  const auto bb = bounds();
  const Eigen::Vector2d w = nlp.Initial().box_widening;
  ASSERT_GT(w.x(), 0.0);
  ASSERT_GT(w.y(), 0.0);
  int changed_rows = 0, changed_vars = 0, box_row = 0;
  for (int r = 0; r < sz.m; ++r) {
    const int fam = nlp.ConstraintFamily(r);
    if (fam == kFamKinematicBox) {
      const int axis = box_row++ % 3;
      if (axis == 0) {
        EXPECT_EQ(bb[2][r], -(options_.box.x_half + w.x())) << r;
        EXPECT_EQ(bb[3][r], options_.box.x_half + w.x()) << r;
      }
      if (axis == 1) {
        // One side is the widened outboard limit, the other the fixed inboard one.
        const bool positive_side = bb[3][r] == options_.box.y_outboard + w.y();
        EXPECT_EQ(positive_side ? bb[2][r] : bb[3][r],
                  positive_side ? -options_.box.y_inboard : options_.box.y_inboard)
            << r;
        if (!positive_side) {
          EXPECT_EQ(bb[2][r], -(options_.box.y_outboard + w.y())) << r;
        }
      }
      if (axis == 2) {
        EXPECT_EQ(bb[2][r], options_.box.z_min) << r;
        EXPECT_EQ(bb[3][r], options_.box.z_max) << r;
      }
    }
    if (ba[2][r] != bb[2][r] || ba[3][r] != bb[3][r]) {
      ++changed_rows;
      EXPECT_EQ(fam, kFamKinematicBox) << "row " << r << " (" << NlpFamilyName(fam) << ")";
    }
  }
  for (int v = 0; v < sz.n; ++v) {
    if (ba[0][v] != bb[0][v] || ba[1][v] != bb[1][v]) {
      ++changed_vars;
      // x_0 (initial); a free c_0's height bound (contact_bounds) follows the initial height.
      const int foot0 = nlp.Layout().Foot(0);
      const bool free_foot0_z = options_.free_initial_feet && v >= foot0 && v < foot0 + 12 &&
                                (v - foot0) % 3 == 2 &&
                                nlp.VariableFamily(v) == kFamContactBounds;
      EXPECT_TRUE(nlp.VariableFamily(v) == kFamInitial || free_foot0_z) << "variable " << v;
    }
  }
  // Every box x and y row of the 19 intervals k >= 1 and 4 legs, and the non-zero entries of
  // x_0 (and c_0) that differ between the conditions.
  EXPECT_EQ(changed_rows, 2 * 4 * (nlp.Layout().NumIntervals() - 1));
  EXPECT_GE(changed_vars, 12);
}

TEST_F(LandingProblem, InitialHeightPutsTheLowestFootOneStepAboveTheGround) {
  FallCondition c;
  c.rpy = Eigen::Vector3d(0.2, 0.6, -0.3);
  c.v_W = Eigen::Vector3d(0.5, 0.2, -4.0);
  const InitialState s = MakeInitialState(srbm_, options_, c);
  double lowest_foot = 1e9;
  for (int l = 0; l < 4; ++l) lowest_foot = std::min(lowest_foot, s.c0(3 * l + 2));
  EXPECT_NEAR(lowest_foot, 4.0 * options_.dt[0], 1e-12);
  // Each foot l_td below its hip along the body's -z axis (body_frame feet).
  const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(c.rpy);
  LandingNlpOptions bf = options_;
  bf.initial_feet = InitialFeet::kBodyFrame;
  const InitialState sb = MakeInitialState(srbm_, bf, c);
  lowest_foot = 1e9;
  for (int l = 0; l < 4; ++l) lowest_foot = std::min(lowest_foot, sb.c0(3 * l + 2));
  EXPECT_NEAR(lowest_foot, 4.0 * options_.dt[0], 1e-12);
  for (int l = 0; l < 4; ++l) {
    const Eigen::Vector3d hip = sb.x0.head<3>() + r * srbm_.hip_in_body[l];
    EXPECT_NEAR((hip - sb.c0.segment<3>(3 * l)).norm(), options_.l_td, 1e-12);
    EXPECT_LT((r.transpose() * (sb.c0.segment<3>(3 * l) - hip) -
               Eigen::Vector3d(0, 0, -options_.l_td)).norm(), 1e-12);
  }
  // world_vertical: straight below in the world, and still one step above the ground.
  LandingNlpOptions wv = options_;
  wv.initial_feet = InitialFeet::kWorldVertical;
  const InitialState sw = MakeInitialState(srbm_, wv, c);
  lowest_foot = 1e9;
  for (int l = 0; l < 4; ++l) {
    lowest_foot = std::min(lowest_foot, sw.c0(3 * l + 2));
    const Eigen::Vector3d hip = sw.x0.head<3>() + r * srbm_.hip_in_body[l];
    EXPECT_LT((hip - sw.c0.segment<3>(3 * l) - Eigen::Vector3d(0, 0, wv.l_td)).norm(), 1e-12);
  }
  EXPECT_NEAR(lowest_foot, 4.0 * options_.dt[0], 1e-12);
  // b(v) uses the body-frame velocity, per axis, saturating at v_max.
  const Eigen::Vector3d v_B = r.transpose() * c.v_W;
  EXPECT_NEAR(s.box_widening.x(), 0.15 * std::min(std::abs(v_B.x()), 2.0) / 2.0, 1e-12);
  EXPECT_NEAR(s.box_widening.y(), 0.25 * std::min(std::abs(v_B.y()), 2.0) / 2.0, 1e-12);
}

TEST_F(LandingProblem, PackUnpackRoundTrip) {
  for (bool kin : {true, false}) {
    LandingNlpOptions o = options_;
    o.kinematics = kin;
    LandingNlp nlp(model_, srbm_, o);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> x(nlp.Sizes().n);
    for (double& v : x) v = u(rng);
    const LandingPlan plan = nlp.Unpack(x);
    EXPECT_EQ(plan.x.cols(), o.NumKnots());
    EXPECT_EQ(plan.c.cols(), o.NumKnots() - 1);
    EXPECT_NEAR(plan.t.back(), 0.75, 1e-12);
    const std::vector<double> back = nlp.Pack(plan);
    ASSERT_EQ(back.size(), x.size());
    for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(back[i], x[i], 1e-14 * nlp.ForceScale()) << i;
    // Forces come out physical.
    EXPECT_NEAR(plan.f(2, 4), nlp.ForceScale() * x[nlp.Layout().Force(4) + 2], 1e-12);
  }
}

TEST_F(LandingProblem, SetConditionKeepsTheStructureAndRefixesTheInitialState) {
  LandingNlp nlp(model_, srbm_, options_);
  const NlpSizes before = nlp.Sizes();
  std::vector<int> r0(before.nnz_hess), c0(before.nnz_hess);
  nlp.HessianStructure(r0, c0);
  FallCondition c;
  c.rpy = Eigen::Vector3d(-0.4, 0.9, 1.0);
  c.v_W = Eigen::Vector3d(-1.0, 1.2, -5.0);
  nlp.SetCondition(c);
  const NlpSizes after = nlp.Sizes();
  EXPECT_EQ(before.n, after.n);
  EXPECT_EQ(before.m, after.m);
  EXPECT_EQ(before.nnz_jac, after.nnz_jac);
  EXPECT_EQ(before.nnz_hess, after.nnz_hess);
  std::vector<int> r1(after.nnz_hess), c1(after.nnz_hess);
  nlp.HessianStructure(r1, c1);
  EXPECT_EQ(r0, r1);
  EXPECT_EQ(c0, c1);
  std::vector<double> xl(after.n), xu(after.n), gl(after.m), gu(after.m);
  nlp.Bounds(xl, xu, gl, gu);
  const InitialState s = MakeInitialState(srbm_, options_, c);
  for (int i = 0; i < 12; ++i) {
    EXPECT_DOUBLE_EQ(xl[i], s.x0(i));
    EXPECT_DOUBLE_EQ(xu[i], s.x0(i));
    EXPECT_EQ(nlp.VariableFamily(i), kFamInitial);
  }
  std::vector<double> x0(after.n);
  nlp.InitialPoint(x0);
  for (int i = 0; i < after.n; ++i) {
    EXPECT_GE(x0[i], xl[i] - 1e-12) << i;
    if (nlp.VariableFamily(i) == kFamInitial) {
      EXPECT_DOUBLE_EQ(x0[i], xl[i]);
    }
  }
  EXPECT_THROW(nlp.SetCondition(FallCondition{Eigen::Vector3d(0, 2.0, 0), {}, {}}), common::ConfigError);
}

// A robot standing still at the nominal height: every family is satisfied exactly (up to IK).
LandingPlan StandingPlan(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                         const LandingNlpOptions& o) {
  FallCondition c;
  c.v_W.setZero();
  const InitialState s = MakeInitialState(srbm, o, c);
  LandingPlan p;
  const int nk = o.NumKnots(), ni = nk - 1;
  p.t.assign(nk, 0.0);
  for (int k = 1; k < nk; ++k) p.t[k] = p.t[k - 1] + o.dt[k - 1];
  p.x = s.x0.replicate(1, nk);
  p.c = s.c0.replicate(1, ni);
  p.f = Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, ni);
  for (int l = 0; l < 4; ++l) p.f.row(3 * l + 2).setConstant(srbm.mass * srbm.gravity / 4.0);
  p.q.setZero(12, ni);
  if (o.kinematics) FillJointAnglesByIk(model, p);
  return p;
}

TEST_F(LandingProblem, CheckerFindsNoViolationOnAFeasibleStandingPlan) {
  FallCondition standing;
  standing.v_W.setZero();
  const LandingPlan plan = StandingPlan(model_, srbm_, options_);
  const PlanCheck check = CheckPlan(model_, srbm_, options_, standing, plan);
  EXPECT_TRUE(check.ok) << check.message;
  for (const FamilyViolation& f : check.families) EXPECT_LT(f.max_violation, 1e-9) << f.name;
  EXPECT_FALSE(check.below_ground);
  EXPECT_FALSE(check.restep);
  for (int l = 0; l < 4; ++l) EXPECT_EQ(check.first_contact_knot[l], 0);
  EXPECT_LT(check.max_interval_position_error, 1e-9);
  EXPECT_LT(check.max_interval_orientation_error, 1e-9);
  EXPECT_NEAR(check.peak_total_normal_force, srbm_.mass * srbm_.gravity, 1e-9);
  // The NLP agrees: every row and variable bound holds at the packed plan.
  LandingNlp nlp(model_, srbm_, options_);
  nlp.SetCondition(standing);
  const std::vector<double> x = nlp.Pack(plan);
  const NlpSizes sz = nlp.Sizes();
  std::vector<double> g(sz.m), xl(sz.n), xu(sz.n), gl(sz.m), gu(sz.m);
  nlp.Bounds(xl, xu, gl, gu);
  nlp.Constraints(x, g);
  for (int i = 0; i < sz.m; ++i) {
    EXPECT_GE(g[i], gl[i] - 1e-9) << NlpFamilyName(nlp.ConstraintFamily(i)) << " row " << i;
    EXPECT_LE(g[i], gu[i] + 1e-9) << NlpFamilyName(nlp.ConstraintFamily(i)) << " row " << i;
  }
  for (int i = 0; i < sz.n; ++i) {
    EXPECT_GE(x[i], xl[i] - 1e-9) << i;
    EXPECT_LE(x[i], xu[i] + 1e-9) << i;
  }
}

TEST_F(LandingProblem, CheckerFlagsHandBrokenPlans) {
  FallCondition standing;
  standing.v_W.setZero();
  const LandingPlan good = StandingPlan(model_, srbm_, options_);
  {  // A foot below the ground.
    LandingPlan p = good;
    p.c(2, 5) = -0.05;
    p.q.col(5) = good.q.col(5);
    const PlanCheck c = CheckPlan(model_, srbm_, options_, standing, p);
    EXPECT_FALSE(c.ok);
    EXPECT_GT(c.families[kFamContactBounds].max_violation, 0.049);
    EXPECT_EQ(c.families[kFamContactBounds].worst_knot, 5);
    EXPECT_TRUE(c.below_ground);
  }
  {  // A knee driven through the floor by the joint angles (FK no longer matches the foot).
    LandingPlan p = good;
    p.q(3 * 1 + 1, 7) = -1.5;
    p.q(3 * 1 + 2, 7) = 0.0;
    const PlanCheck c = CheckPlan(model_, srbm_, options_, standing, p);
    EXPECT_FALSE(c.ok);
    EXPECT_GT(c.families[kFamFootFk].max_violation, 0.05);
    EXPECT_EQ(c.families[kFamFootFk].worst_leg, 1);
  }
  {  // A re-step: one leg unloads after touching down (forces moved to the other legs keep the
     // translational dynamics but not the moments).
    LandingPlan p = good;
    p.f(3 * 2 + 2, 9) = 0.0;
    const PlanCheck c = CheckPlan(model_, srbm_, options_, standing, p);
    EXPECT_FALSE(c.ok);
    EXPECT_TRUE(c.restep);
    EXPECT_GT(c.families[kFamDynamics].max_violation, 1e-3);
    EXPECT_EQ(c.families[kFamDynamics].worst_knot, 9);
  }
  {  // Torque over the limit: 8x body weight on one leg at one interval.
    LandingPlan p = good;
    p.f(3 * 0 + 2, 4) *= 32.0;
    const PlanCheck c = CheckPlan(model_, srbm_, options_, standing, p);
    EXPECT_FALSE(c.ok);
    EXPECT_GT(c.families[kFamTorque].max_violation, 1.0);
    EXPECT_EQ(c.families[kFamTorque].worst_knot, 4);
    EXPECT_EQ(c.families[kFamTorque].worst_leg, 0);
  }
  {  // Friction: a horizontal force beyond the pyramid.
    LandingPlan p = good;
    p.f(3 * 3 + 0, 2) = 0.9 * p.f(3 * 3 + 2, 2);
    const PlanCheck c = CheckPlan(model_, srbm_, options_, standing, p);
    EXPECT_GT(c.families[kFamFriction].max_violation, 0.3 * p.f(3 * 3 + 2, 2));
    EXPECT_FALSE(c.ok);
  }
  {  // A slipping stance foot.
    LandingPlan p = good;
    for (int k = 12; k < p.c.cols(); ++k) p.c(3 * 1 + 0, k) += 0.02;
    const PlanCheck c = CheckPlan(model_, srbm_, options_, standing, p);
    EXPECT_NEAR(c.families[kFamNoSlip].max_violation, 0.02 * srbm_.mass * srbm_.gravity / 4 - 1e-3, 1e-9);
    EXPECT_EQ(c.families[kFamNoSlip].worst_knot, 11);
  }
}

// The checker and the NLP are independent implementations of the same families: at random
// points their per-family maximum violations must agree (families with identical definitions;
// friction is compared in physical units, leg length is squared in the NLP).
TEST_F(LandingProblem, CheckerAgreesWithTheNlpConstraintValues) {
  for (Transcription tr : {Transcription::kForwardEuler, Transcription::kTrapezoidal,
                           Transcription::kTrapezoidalFull}) {
    LandingNlpOptions o = options_;
    o.transcription = tr;
    o.knee_constraint = tr == Transcription::kTrapezoidal;
    o.knee_min_height = 0.3;  // active at the guess, so the comparison is not 0 == 0
    LandingNlp nlp(model_, srbm_, o);
    FallCondition c;
    c.rpy = Eigen::Vector3d(0.2, 0.4, -0.2);
    c.omega_B = Eigen::Vector3d(0.3, 0.5, -0.4);
    c.v_W = Eigen::Vector3d(1.0, -0.5, -3.0);
    nlp.SetCondition(c);
    const NlpSizes sz = nlp.Sizes();
    std::vector<double> x(sz.n), g(sz.m), xl(sz.n), xu(sz.n), gl(sz.m), gu(sz.m);
    nlp.InitialPoint(x);
    std::mt19937 rng(5);
    std::normal_distribution<double> n01(0.0, 1.0);
    for (int i = 0; i < sz.n; ++i)
      if (nlp.VariableFamily(i) != kFamInitial) x[i] += 0.02 * n01(rng);
    nlp.Bounds(xl, xu, gl, gu);
    nlp.Constraints(x, g);
    std::vector<double> fam(kNumFamilies, 0.0);
    for (int i = 0; i < sz.m; ++i)
      fam[nlp.ConstraintFamily(i)] = std::max({fam[nlp.ConstraintFamily(i)], gl[i] - g[i], g[i] - gu[i]});
    const PlanCheck check = CheckPlan(model_, srbm_, o, c, nlp.Unpack(x));
    if (o.knee_constraint) {
      EXPECT_GT(fam[kFamKneeHeight], 1e-3);
    }
    for (int f : {kFamDynamics, kFamComplementarity, kFamNoSlip, kFamKinematicBox, kFamFootFk, kFamTorque,
                  kFamKneeHeight}) {
      EXPECT_NEAR(check.families[f].max_violation, fam[f], 1e-9 + 1e-9 * fam[f])
          << NlpFamilyName(f) << " " << TranscriptionName(tr);
    }
    EXPECT_NEAR(check.families[kFamFriction].max_violation, nlp.ForceScale() * fam[kFamFriction], 1e-9);
    EXPECT_GT(fam[kFamDynamics], 1e-3);  // the perturbation is visible
  }
}

TEST_F(LandingProblem, PhysicalGuessOfALevelDropLandsAllFeetAtKnotOne) {
  FallCondition c;
  c.v_W = Eigen::Vector3d(0.0, 0.0, -3.0);
  const LandingPlan p = MakePhysicalGuess(model_, srbm_, options_, c);
  const PlanCheck check = CheckPlan(model_, srbm_, options_, c, p);
  for (int l = 0; l < 4; ++l) EXPECT_EQ(check.first_contact_knot[l], 1) << l;
  EXPECT_FALSE(check.restep);
  // Exact where the guess is feasible by construction.
  for (int f : {kFamInitial, kFamComplementarity, kFamNoSlip, kFamTerminal, kFamContactBounds, kFamStateBounds})
    EXPECT_LT(check.families[f].max_violation, 1e-9) << NlpFamilyName(f);
  EXPECT_NEAR(p.x(2, options_.NumKnots() - 1), options_.z_ref, 1e-9);
  // Translational dynamics and p / Theta updates hold exactly: only the omega rows may have a
  // defect (the guess's attitude path is not driven by its forces).
  LandingNlp nlp(model_, srbm_, options_);
  nlp.SetCondition(c);
  const std::vector<double> x = nlp.Pack(p);
  std::vector<double> g(nlp.Sizes().m);
  nlp.Constraints(x, g);
  const int ni = options_.NumKnots() - 1;
  int row = 0;
  for (int i = 0; i < nlp.Sizes().m && row < ni * 12; ++i) {
    if (nlp.ConstraintFamily(i) != kFamDynamics) continue;
    const int comp = row % 12;
    if (comp < 6 || comp >= 9) {
      EXPECT_NEAR(g[i], 0.0, 1e-9) << "interval " << row / 12 << " comp " << comp;
    }
    ++row;
  }
  // Joint angles are the crouch by default.
  EXPECT_NEAR(p.q(1, 3), -0.8, 1e-15);
  EXPECT_NEAR(p.q(2, 3), 1.6, 1e-15);
}

TEST_F(LandingProblem, PhysicalGuessOfAPitchedDropTouchesWithTheFrontLegsFirst) {
  FallCondition c;
  c.rpy = Eigen::Vector3d(0.0, 0.5, 0.0);  // nose down
  c.v_W = Eigen::Vector3d(0.0, 0.0, -3.0);
  LandingNlpOptions o = options_;
  o.guess_joint_angles = GuessJointAngles::kInverseKinematics;
  const LandingPlan p = MakePhysicalGuess(model_, srbm_, o, c);
  const PlanCheck check = CheckPlan(model_, srbm_, o, c, p);
  EXPECT_EQ(check.first_contact_knot[0], 1);
  EXPECT_EQ(check.first_contact_knot[1], 1);
  EXPECT_GT(check.first_contact_knot[2], 1);
  EXPECT_GT(check.first_contact_knot[3], 1);
  EXPECT_LT(check.families[kFamComplementarity].max_violation, 1e-9);
  EXPECT_LT(check.families[kFamTerminal].max_violation, 1e-9);
  for (int k = 0; k < p.q.cols(); ++k)
    for (int j = 0; j < 12; ++j) {
      EXPECT_GE(p.q(j, k), model_.nlp_q_min[j % 3] - 1e-12);
      EXPECT_LE(p.q(j, k), model_.nlp_q_max[j % 3] + 1e-12);
    }
}

}  // namespace
}  // namespace landkit::solvers
