// `landkit drop` and its closed-loop harness (analyses/closed_loop.h, drop_config.h):
// - the harness ticks the controller at the control rate and records every physics step;
// - scenario files are strict and the initial state puts the lowest foot at the drop height;
// - end to end through the binary: the PD baseline lands a 0.5 m level drop; a 1 m drop with
//   0.3 rad roll under the PD baseline (plain joint PD was measured to flip at >= 0.3 rad);
//   the output files and their headers; bad inputs exit 2 with one line;
// - the landing controller: 0.5 m, 1 m (the default scenario) and 2 m level, 1 m / 0.3 rad
//   roll and 1 m / 30 deg nose-down succeed, an injected solver failure lands plan-free.
#include <sys/wait.h>

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analyses/closed_loop.h"
#include "analyses/drop_config.h"
#include "analyses/plan_latency.h"
#include "plant/leg_kinematics.h"
#include "plant/pd_controller.h"
#include "plant/robot_loader.h"
#include "tests/common/enum_spelling_check.h"
#include "plant/robot_model.h"
#include "plant/rotation.h"
#include "tests/analyses/cli_run.h"
#include "tests/solvers/control/controller_test_util.h"
#include "tests/toolkit/common/test_dir.h"
#include "toolkit/common/error.h"
#include "toolkit/sim/ode_world.h"

namespace landkit::analyses {
namespace {

const plant::RobotModel& Model() {
  static const plant::RobotModel model =
      plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  return model;
}

using landkit::testing::ReadAll;
using landkit::testing::RunResult;
using landkit::testing::SplitCsvLine;

// ---------------------------------------------------------------------------------------------
// Harness

// Counts ticks and records the time of each; holds a PD crouch.
class CountingController final : public plant::Controller {
 public:
  void Reset(const plant::ControllerInput& first) override {
    resets_++;
    t_first_ = first.t;
  }
  plant::ControllerOutput Tick(const plant::ControllerInput& in) noexcept override {
    if (tick_times_.size() < tick_times_.capacity()) tick_times_.push_back(in.t);
    return pd_.Tick(in);
  }
  std::string_view Name() const noexcept override { return "counting"; }
  std::vector<double> tick_times_;
  int resets_ = 0;
  double t_first_ = -1.0;

 private:
  plant::PdHoldController pd_;
};

TEST(ClosedLoop, TicksAtTheControlRateAndRecordsEveryStep) {
  sim::OdeWorld world(Model());
  DropScenario s;
  s.height = 0.2;
  world.Reset(MakeInitialState(Model(), s));
  CountingController c;
  c.tick_times_.reserve(1000);
  ClosedLoopOptions o;
  o.control_divider = 2;
  o.duration = 0.1;
  const ClosedLoopResult r = RunClosedLoop(Model(), world, c, nullptr, o);
  EXPECT_EQ(c.resets_, 1);
  EXPECT_DOUBLE_EQ(c.t_first_, 0.0);
  ASSERT_EQ(r.record.samples.size(), 100u);
  ASSERT_EQ(r.steps.size(), 100u);
  EXPECT_EQ(r.ticks, 50);
  ASSERT_EQ(c.tick_times_.size(), 50u);
  for (int k = 0; k < 50; ++k) EXPECT_NEAR(c.tick_times_[k], 0.002 * k, 1e-12) << k;
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    EXPECT_EQ(r.steps[i].ticked, i % 2 == 0) << i;
    EXPECT_NEAR(r.record.samples[i].t, 0.001 * (i + 1), 1e-12) << i;
  }
  // The board output is the PD law on the encoder readings before the step: nonzero only if
  // the joints moved off the target, and never beyond what the PD gains can produce here.
  EXPECT_TRUE(r.steps.back().tau_cmd.allFinite());
  EXPECT_EQ(r.phase_names, std::vector<std::string>{"counting"});
  EXPECT_GT(r.RealTimeFactor(), 0.0);
  // Still in the air after 0.1 s from 0.2 m: no touchdown events, no contact.
  for (const LoopEvent& e : r.events) EXPECT_NE(e.type, "touchdown");
}

TEST(ClosedLoop, RejectsInvalidOptions) {
  sim::OdeWorld world(Model());
  world.Reset(MakeInitialState(Model(), DropScenario{}));
  plant::ZeroTorqueController z;
  ClosedLoopOptions o;
  o.control_divider = 0;
  EXPECT_THROW(RunClosedLoop(Model(), world, z, nullptr, o), common::ConfigError);
  o.control_divider = 1;
  o.duration = std::nan("");
  EXPECT_THROW(RunClosedLoop(Model(), world, z, nullptr, o), common::ConfigError);
}

// ---------------------------------------------------------------------------------------------
// Simulated plan latency (plan_latency.h) with a scripted source that sleeps (no Ipopt)

// Polls `ch` as a closed loop would: AwaitDue before each tick's Poll, simulated time in 2 ms
// ticks. Returns the simulated release time (or -1) and the worst single Poll wall time.
struct PollRun {
  double t_release = -1.0;
  double worst_poll = 0.0;
  solvers::PlanResponse response;
};
PollRun RunUntilRelease(SimulatedLatencyChannel& ch, double t_end) {
  PollRun run;
  run.response.result.plan = solvers::MakePlanBuffer(ch.NumKnots());
  for (double t = 0.0; t < t_end; t += 0.002) {
    ch.AwaitDue(t);
    const auto t0 = std::chrono::steady_clock::now();
    const bool got = ch.Poll(t, &run.response);
    run.worst_poll = std::max(
        run.worst_poll, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (got) {
      run.t_release = t;
      break;
    }
  }
  return run;
}

std::unique_ptr<solvers::PlanWorker> SleepingWorker(double sleep_s) {
  return std::make_unique<solvers::PlanWorker>(
      std::make_unique<solvers::testing::GuessSource>(Model(), sleep_s), solvers::PlanWorkerOptions{});
}

TEST(PlanLatency, FixedReleasesAtRequestPlusLatencyWhateverTheSolveTakes) {
  for (double sleep_s : {0.0, 0.15}) {
    PlanLatencyOptions o;
    o.mode = PlanLatencyMode::kFixed;
    o.latency = 0.1;
    SimulatedLatencyChannel ch(SleepingWorker(sleep_s), o);
    ch.Request(0.0, solvers::FallCondition{});
    const PollRun run = RunUntilRelease(ch, 1.0);
    EXPECT_NEAR(run.t_release, 0.1, 1e-9) << "solve sleeps " << sleep_s;
    EXPECT_LT(run.worst_poll, 0.01) << "Poll waited; only AwaitDue may";
    if (sleep_s > 0.0) {
      EXPECT_GT(ch.WaitWallTime(), 0.03) << "the simulation must have held for the solve";
      EXPECT_GE(ch.Waits(), 1);
    }
  }
}

// solve_cpu: a source that sleeps uses almost no CPU, so its plan is due almost at once in
// simulated time even though it took 0.2 s of wall time; one that spins for 50 ms of CPU is
// released 50 ms (plus a tick) after the request.
class SpinningSource final : public solvers::PlanSource {
 public:
  explicit SpinningSource(double cpu_s) : inner_(Model()), cpu_s_(cpu_s) {}
  int NumKnots() const override { return inner_.NumKnots(); }
  void Solve(const solvers::FallCondition& c, const solvers::LandingPlan* warm,
             const std::atomic<bool>& cancel, solvers::PlanSourceResult* out) override {
    timespec a{}, b{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
    volatile double x = 0.0;
    for (;;) {
      for (int i = 0; i < 10000; ++i) x = x + 1e-9 * i;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
      if ((b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec) >= cpu_s_) break;
    }
    inner_.Solve(c, warm, cancel, out);
  }

 private:
  solvers::testing::GuessSource inner_;
  double cpu_s_;
};

TEST(PlanLatency, SolveCpuReleasesAfterTheSolvesOwnCpuTime) {
  PlanLatencyOptions o;
  o.mode = PlanLatencyMode::kSolveCpu;
  {
    SimulatedLatencyChannel ch(SleepingWorker(0.2), o);
    ch.Request(0.0, solvers::FallCondition{});
    const PollRun run = RunUntilRelease(ch, 1.0);
    ASSERT_GE(run.t_release, 0.0);
    EXPECT_LT(run.t_release, 0.05) << "a sleeping solve has little CPU time";
    EXPECT_GE(run.response.solve_wall_time, 0.2);
    EXPECT_GE(run.t_release, run.response.solve_cpu_time);
  }
  {
    auto worker = std::make_unique<solvers::PlanWorker>(std::make_unique<SpinningSource>(0.05),
                                                        solvers::PlanWorkerOptions{});
    SimulatedLatencyChannel ch(std::move(worker), o);
    ch.Request(0.0, solvers::FallCondition{});
    const PollRun run = RunUntilRelease(ch, 1.0);
    ASSERT_GE(run.t_release, 0.0);
    EXPECT_GE(run.response.solve_cpu_time, 0.05);
    EXPECT_GE(run.t_release, run.response.solve_cpu_time - 1e-12);
    EXPECT_LT(run.t_release, run.response.solve_cpu_time + 0.0021) << "released late";
    EXPECT_LT(run.worst_poll, 0.01);
  }
}

TEST(PlanLatency, ModesParseAndValidate) {
  EXPECT_EQ(ParsePlanLatencyMode("solve_cpu", "x"), PlanLatencyMode::kSolveCpu);
  EXPECT_EQ(ParsePlanLatencyMode("fixed", "x"), PlanLatencyMode::kFixed);
  EXPECT_EQ(ParsePlanLatencyMode("measured", "x"), PlanLatencyMode::kMeasured);
  EXPECT_THROW(ParsePlanLatencyMode("deterministic", "x"), common::ConfigError);
  landkit::testing::ExpectCompleteSpellings(
      kPlanLatencyModeNames,
      {PlanLatencyMode::kFixed, PlanLatencyMode::kSolveCpu, PlanLatencyMode::kMeasured});
  PlanLatencyOptions o;
  o.latency = -0.1;
  EXPECT_THROW(o.Validate(), common::ConfigError);
}

// ---------------------------------------------------------------------------------------------
// Scenario files

TEST(DropConfig, DefaultScenarioLoadsAndPlacesTheLowestFootAtTheHeight) {
  const DropScenario s =
      LoadDropScenario(LANDKIT_SOURCE_DIR "/data/scenarios/drop_default.yaml");
  EXPECT_DOUBLE_EQ(s.height, 1.0);
  EXPECT_EQ(s.ControlDivider(), 2);
  for (const Eigen::Vector3d& rpy : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.3, -0.2, 0.5)}) {
    DropScenario t = s;
    t.rpy = rpy;
    const sim::InitialState init = MakeInitialState(Model(), t);
    const Eigen::Matrix3d R = plant::RotationFromEulerZYX<double>(rpy);
    double lowest = 1e9;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const Eigen::Vector3d q = init.q.segment<3>(3 * leg);
      lowest = std::min(lowest,
                        (init.p_W + R * plant::FootPositionInBody<double>(Model().legs, leg, q)).z());
    }
    EXPECT_NEAR(lowest - Model().contact.foot_radius, 1.0, 1e-12);
    EXPECT_EQ(init.rpy, rpy);
  }
}

// The optional soft-contact keys reach the world options; absent, the world's defaults.
TEST(DropConfig, ContactKeysReachTheWorldOptions) {
  const DropScenario def =
      LoadDropScenario(LANDKIT_SOURCE_DIR "/data/scenarios/drop_default.yaml");
  EXPECT_DOUBLE_EQ(DropWorldOptions(def).contact_erp, sim::OdeWorldOptions{}.contact_erp);
  EXPECT_DOUBLE_EQ(DropWorldOptions(def).contact_cfm, sim::OdeWorldOptions{}.contact_cfm);
  const DropScenario s =
      LoadDropScenario(LANDKIT_SOURCE_DIR "/data/scenarios/drop_contact_erp02.yaml");
  EXPECT_DOUBLE_EQ(DropWorldOptions(s).contact_erp, 0.2);
  EXPECT_DOUBLE_EQ(DropWorldOptions(s).contact_cfm, 1e-5);
}

TEST(DropConfig, PdLandingFileMatchesTheDocumentedGains) {
  const plant::PdHoldOptions o =
      LoadPdLandingConfig(LANDKIT_SOURCE_DIR "/data/controllers/pd_landing.yaml");
  const plant::PdHoldOptions def;
  EXPECT_EQ(o.q_target, def.q_target);
  EXPECT_EQ(o.kp, def.kp);
  EXPECT_EQ(o.kd, def.kd);
}

class DropConfigFile : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    const std::filesystem::path p = dir_.path() / "scenario.yaml";
    std::ofstream(p) << text;
    return p.string();
  }
  std::string Default() { return ReadAll(LANDKIT_SOURCE_DIR "/data/scenarios/drop_default.yaml"); }
  landkit::testing::TempDir dir_;
};

TEST_F(DropConfigFile, UnknownKeyIsNamed) {
  const std::string path = Write(Default() + "gravity: 9.81\n");
  try {
    LoadDropScenario(path);
    FAIL() << "no error";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("gravity"), std::string::npos) << e.what();
  }
}

TEST_F(DropConfigFile, BadValuesAreRejected) {
  std::string text = Default();
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
  };
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"height: 1.0", "height: .nan"},
           {"height: 1.0", "height: -0.1"},
           {"friction: 0.75", "friction: -0.5"},
           {"time_step: 0.001", "time_step: 0.001\n  contact_erp: 1.5"},
           {"time_step: 0.001", "time_step: 0.001\n  contact_cfm: 0"},
           {"rate: 500", "rate: 300"},      // 1 kHz is not a multiple of 300 Hz
           {"rate: 500", "rate: 2000"},     // faster than the world
           {"rpy: [0.0, 0.0, 0.0]", "rpy: [0.0, 1.6, 0.0]"},
           {"type: landing", "type: mpc"},  // the default scenario uses the landing controller
           {"duration: 2.0", "duration: 0"}}) {
    const std::string path = Write(replace(from, to));
    EXPECT_THROW(LoadDropScenario(path), common::ConfigError) << to;
  }
}

// ---------------------------------------------------------------------------------------------
// End to end


class DropCli : public ::testing::Test {
 protected:
  RunResult Landkit(const std::string& args) {
    return landkit::testing::RunLandkit(args, dir_.path(), dir_.path());
  }
  nlohmann::json Outcome(const std::string& run) {
    return nlohmann::json::parse(ReadAll(dir_.path() / run / "outcome.json"));
  }
  landkit::testing::TempDir dir_;
};

TEST_F(DropCli, PdBaselineLandsHalfMetreLevelDrop) {
  const RunResult r =
      Landkit("drop --controller pd --height 0.5 --duration 1.5 --no-plots --out run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json o = Outcome("run");
  EXPECT_EQ(o["class"], "success") << o["message"];
  EXPECT_NE(r.out.find("outcome success"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("run"), std::string::npos) << r.out;
  // Touchdown of a 0.5 m free fall at sqrt(2 h / g) = 0.319 s.
  for (const char* leg : plant::kLegNames)
    EXPECT_NEAR(o["metrics"]["touchdown_time_s"][leg].get<double>(), std::sqrt(2 * 0.5 / 9.81),
                0.005)
        << leg;
}

// Plain joint PD was measured to flip on every roll >= 0.3 rad. What this
// baseline does at 1 m with 0.3 rad roll is recorded here as measured (see the assertion).
TEST_F(DropCli, PdBaselineOneMetreWithRoll) {
  const RunResult r =
      Landkit("drop --controller pd --height 1.0 --roll 0.3 --duration 2.0 --no-plots --out run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json o = Outcome("run");
  const std::string cls = o["class"];
  std::printf("[ pd 1 m, roll 0.3 ] %s: %s\n", cls.c_str(),
              o["message"].get<std::string>().c_str());
  RecordProperty("outcome", cls);
  EXPECT_EQ(cls, "tipped") << o["message"];
}

// The landing controller (fixed 100 ms simulated plan latency, real Ipopt plans). The stand
// phase used to split m g evenly over the feet, whatever the COM's position over them; the QP
// then absorbed the moment error as floating-base acceleration error and the body pitched
// until a knee touched (the default 1 m drop and 2 m ended knee_contact). With the stand
// phase's forces from the body tasks' wrench (DistributeWrench) they end `success`.
// PD vs landing at commit time: 0.5 m success / success, 1 m success / success, 2 m
// body_contact / success, 1 m roll 0.3 tipped / success, 1 m 30 deg nose-down tipped / success.
// Also: the manifest records the options in effect (the planner's knee bound override with the
// NLP file's value it replaced, the Ipopt options), and every plan release says how it started.
TEST_F(DropCli, LandingControllerHalfMetreLevelDropSucceeds) {
  const RunResult r = Landkit("drop --controller landing --height 0.5 --no-plots --out run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json o = Outcome("run");
  EXPECT_EQ(o["class"], "success") << o["message"];
  EXPECT_NE(r.out.find("phases airborne -> stance -> final"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("re-plans: median"), std::string::npos) << r.out;
  ASSERT_TRUE(o.contains("plans"));
  EXPECT_GE(o["plans"]["first_iterations"].get<int>(), 1);

  const nlohmann::json m =
      nlohmann::json::parse(ReadAll(dir_.path() / "run" / "manifest.json"));
  const nlohmann::json& c = m["config"]["controller"];
  EXPECT_EQ(c["type"], "landing");
  EXPECT_EQ(c["touchdown"]["detection"], "momentum");
  EXPECT_TRUE(c["wbc"].contains("qp"));
  const nlohmann::json& knee = c["planner"]["nlp"]["knee_min_height_override"];
  EXPECT_DOUBLE_EQ(knee["controller_value"].get<double>(), 0.04);
  EXPECT_DOUBLE_EQ(knee["nlp_file_value"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(c["planner"]["nlp"]["knee_min_height"].get<double>(), 0.04);
  EXPECT_EQ(c["planner"]["ipopt"]["option_file_name"], "");
  EXPECT_EQ(c["planner"]["ipopt"]["max_iter"], 300);
  EXPECT_EQ(c["planner"]["cold_start"], "two_stage");

  const std::string events = ReadAll(dir_.path() / "run" / "events.csv");
  EXPECT_NE(events.find(",plan_used,start,warm_iterations,"), std::string::npos);
  EXPECT_NE(events.find(",cold,"), std::string::npos) << "the first plan is solved cold";
}

// The README's main job: the default scenario (1 m level, landing controller).
TEST_F(DropCli, LandingControllerDefaultDropSucceeds) {
  const RunResult r = Landkit("drop --no-plots --out run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json o = Outcome("run");
  EXPECT_EQ(o["class"], "success") << o["message"];
  EXPECT_NE(r.out.find("phases airborne -> stance -> final"), std::string::npos) << r.out;
}

TEST_F(DropCli, LandingControllerTwoMetreLevelDropSucceeds) {
  const RunResult r = Landkit("drop --controller landing --height 2.0 --no-plots --out run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json o = Outcome("run");
  EXPECT_EQ(o["class"], "success") << o["message"];
}

// Where the PD baseline tips (PdBaselineOneMetreWithRoll above).
TEST_F(DropCli, LandingControllerOneMetreWithRollLands) {
  const RunResult r =
      Landkit("drop --controller landing --height 1.0 --roll 0.3 --no-plots --out run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json o = Outcome("run");
  EXPECT_EQ(o["class"], "success") << o["message"];
}

// 30 deg nose-down from 1 m (the PD baseline tips over). Before the stance force feedback and
// the knee bound of data/controllers/landing.yaml a hind knee touched in stance (the plan put
// the hind thighs nearly vertical, knee joint centre bounded at 0 m while the knee is a sphere).
TEST_F(DropCli, LandingControllerNoseDownSucceeds) {
  const RunResult r = Landkit(
      "drop --controller landing --height 1.0 --pitch 0.5235987755982988 --no-plots --out run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json o = Outcome("run");
  EXPECT_EQ(o["class"], "success") << o["message"];
  EXPECT_NE(r.out.find("phases airborne -> stance -> final"), std::string::npos) << r.out;
}

// Three drops a new user tried outside the tests above, each once a failure: 2.5 m with
// v_x 1 m/s (a 6.9 m/s impact, beyond Table 1's 6 m/s: it lands because the first 50 ms of
// stance use the impact MPC with 10 ms first steps; with stance.mpc.impact.time 0 the knees
// reach their stops and it tips, reports/closed_loop.md section 10), 1.5 m nose up 0.8 rad
// (once knee contact) and 2.5 m rolling at 0.4 rad/s (once slipped). Default fixed latency:
// the runs are deterministic.
TEST_F(DropCli, LandingControllerLandsTheEvidenceDrops) {
  for (const char* args : {"--height 2.5 --vx 1.0", "--height 1.5 --pitch -0.8",
                           "--height 2.5 --wx 0.4"}) {
    const RunResult r = Landkit(std::string("drop --controller landing ") + args +
                                " --no-plots --out run");
    ASSERT_EQ(r.exit_code, 0) << args << ": " << r.err;
    const nlohmann::json o = Outcome("run");
    EXPECT_EQ(o["class"], "success") << args << ": " << o["message"];
  }
}

// Every solve fails: the touchdown comes without a plan, the controller says so (a
// no_plan_landing event, the outcome's no_plan flag) and lands plan-free (stance on the
// detected feet, the fall stopped, level): a 0.5 m level drop lands.
TEST_F(DropCli, LandingControllerInjectedSolverFailureLandsPlanFree) {
  const RunResult r = Landkit(
      "drop --controller landing --height 0.5 --inject-failure-after 0 --no-plots --out run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json o = Outcome("run");
  EXPECT_EQ(o["class"], "success") << o["message"];
  EXPECT_TRUE(o["flags"]["no_plan"].get<bool>()) << o["message"];
  EXPECT_NE(r.out.find("phases airborne -> final"), std::string::npos) << r.out;
  const std::string events = ReadAll(dir_.path() / "run" / "events.csv");
  EXPECT_NE(events.find("injected_failure"), std::string::npos);
  EXPECT_NE(events.find("no_plan_landing"), std::string::npos);
  EXPECT_EQ(events.find(",stance,"), std::string::npos) << "never in stance without a plan";
}

TEST_F(DropCli, WritesOutputsWithHeadersAndIncreasingTime) {
  const RunResult r = Landkit("drop --controller pd --height 0.3 --duration 1.0 --out run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::filesystem::path run = dir_.path() / "run";
  for (const char* f : {"timeseries.csv", "events.csv", "outcome.json", "manifest.json"})
    EXPECT_TRUE(std::filesystem::exists(run / f)) << f;
  // Plots: scripts always; PNGs when gnuplot is installed (it is a declared dependency).
  for (const char* p : {"body", "grf", "torques"}) {
    EXPECT_TRUE(std::filesystem::exists(run / (std::string(p) + ".gp"))) << p;
    EXPECT_TRUE(std::filesystem::exists(run / (std::string(p) + ".png"))) << p << "\n" << r.err;
  }

  std::ifstream ts(run / "timeseries.csv");
  std::string line;
  ASSERT_TRUE(std::getline(ts, line));
  const std::vector<std::string> header = SplitCsvLine(line);
  ASSERT_FALSE(header.empty());
  EXPECT_EQ(header[0], "t");
  for (const char* col : {"pz", "roll", "pitch", "yaw", "wx", "vz", "fr_q_abad", "hl_qd_knee",
                          "fl_tau_cmd_hip", "hr_tau_knee", "fr_force_z", "hl_force_des_z",
                          "fl_contact", "phase"})
    EXPECT_NE(std::find(header.begin(), header.end(), col), header.end()) << col;
  std::vector<std::string> sorted = header;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "duplicate column";
  int rows = 0;
  double last_t = -1.0;
  while (std::getline(ts, line)) {
    const std::vector<std::string> cells = SplitCsvLine(line);
    ASSERT_EQ(cells.size(), header.size()) << "row " << rows;
    const double t = std::strtod(cells[0].c_str(), nullptr);
    ASSERT_GT(t, last_t) << "row " << rows;
    last_t = t;
    ++rows;
  }
  EXPECT_EQ(rows, 1000);  // 1 s at 1 kHz, one row per physics step
  EXPECT_NEAR(last_t, 1.0, 1e-9);

  std::ifstream ev(run / "events.csv");
  ASSERT_TRUE(std::getline(ev, line));
  EXPECT_EQ(line.rfind("t,type,source,leg,request_id,t_request,latency,solve_wall_time,"
                       "solve_cpu_time,joint_jump,status,iterations,plan_ok,plan_used,",
                       0),
            0u)
      << line;
  int touchdowns = 0;
  while (std::getline(ev, line)) touchdowns += line.find(",touchdown,world,") != std::string::npos;
  EXPECT_EQ(touchdowns, 4);

  const nlohmann::json o = Outcome("run");
  for (const char* k : {"class", "message", "flags", "metrics", "loop", "phases"})
    EXPECT_TRUE(o.contains(k)) << k;
  EXPECT_GT(o["loop"]["real_time_factor"].get<double>(), 0.0);
  const nlohmann::json m = nlohmann::json::parse(ReadAll(run / "manifest.json"));
  EXPECT_EQ(m["command"], "drop");
  EXPECT_EQ(m["config"]["scenario"]["controller"], "pd");
}

TEST_F(DropCli, BadInputsExit2WithOneLine) {
  const std::string nonexistent = (dir_.path() / "none.yaml").string();
  {
    std::ofstream(dir_.path() / "bad.yaml")
        << ReadAll(LANDKIT_SOURCE_DIR "/data/scenarios/drop_default.yaml") << "wind: 3.0\n";
  }
  for (const std::string& args :
       {std::string("drop --height nan --no-plots --out x"),
        std::string("drop --height -0.5 --no-plots --out x"),
        std::string("drop --friction -0.2 --no-plots --out x"),
        std::string("drop --pitch 1.6 --no-plots --out x"),
        std::string("drop --controller mpc --no-plots --out x"),
        std::string("drop --scenario bad.yaml --no-plots --out x"),
        std::string("drop --scenario ") + nonexistent + " --no-plots --out x",
        std::string("drop --controller pd --latency 0.2 --no-plots --out x")}) {
    const RunResult r = Landkit(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("landkit: error: ", 0), 0u) << args << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir_.path() / "x" / "timeseries.csv")) << args;
  }
  const RunResult r = Landkit("drop --scenario bad.yaml --no-plots --out x");
  EXPECT_NE(r.err.find("wind"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace landkit::analyses
