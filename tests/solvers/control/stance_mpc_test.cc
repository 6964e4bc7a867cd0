// StanceMpc (solvers/control/stance_mpc.h): the condensed convex MPC of the stance forces.
//
// Independent reference: the cost is re-evaluated here by simulating the single-rigid-body
// model step by step (the equations of the header, written out again, not the condensed
// matrices), and the MPC's forces must be optimal for that cost: no feasible point on the
// segment towards random feasible force sequences may lower it. Plus: a standing robot gets
// m g / 4 per foot, the friction pyramid and normal bounds hold, bad input is a status, and
// Solve does not allocate (this executable counts heap calls).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "solvers/control/stance_mpc.h"
#include "tests/common/malloc_counter.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

using plant::kNumLegs;
using Forces = std::array<Eigen::Vector3d, kNumLegs>;

constexpr double kMass = 9.0, kG = 9.81;
const Eigen::Matrix3d kInertia = Eigen::Vector3d(0.07, 0.26, 0.24).asDiagonal();

Forces StandingFeet(double z_body) {
  Forces feet;
  const double x[] = {0.19, 0.19, -0.19, -0.19}, y[] = {-0.11, 0.11, -0.11, 0.11};
  for (int i = 0; i < kNumLegs; ++i) feet[i] = Eigen::Vector3d(x[i], y[i], z_body - 0.25);
  return feet;
}

// The cost of a force sequence (u[k] for steps k = 0..N-1), by stepping the model: step k is
// first_dt long for k < first_steps and dt after, and its costs count dt_k / dt times.
double SimulatedCost(const StanceMpcOptions& o, const StanceMpcState& x0, const Forces& feet,
                     const StanceMask& contact, const std::vector<StanceMpcState>& ref,
                     const std::vector<Forces>& f_ref, const std::vector<Forces>& u) {
  const Eigen::Matrix3d I_W = x0.R_WB * kInertia * x0.R_WB.transpose();
  Eigen::Vector3d th = Eigen::Vector3d::Zero(), p = x0.p_W, w = x0.omega_W, v = x0.v_W;
  const Eigen::Vector3d gyro = -x0.omega_W.cross(I_W * x0.omega_W);
  double cost = 0.0;
  for (int k = 0; k < o.horizon_steps; ++k) {
    const double dt = k < o.first_steps ? o.first_dt : o.dt, wk = dt / o.dt;
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = gyro;
    for (int i = 0; i < kNumLegs; ++i) {
      if (!contact[i]) continue;
      force += u[k][i];
      moment += (feet[i] - x0.p_W).cross(u[k][i]);
      cost += wk * o.force_weight * (u[k][i] - f_ref[k][i]).squaredNorm();
    }
    const Eigen::Vector3d a = force / kMass - Eigen::Vector3d(0.0, 0.0, kG);
    const Eigen::Vector3d alpha = I_W.lu().solve(moment);
    th += dt * w + 0.5 * dt * dt * alpha;
    p += dt * v + 0.5 * dt * dt * a;
    w += dt * alpha;
    v += dt * a;
    const Eigen::AngleAxisd aa(ref[k].R_WB * x0.R_WB.transpose());
    const Eigen::Vector3d th_ref = aa.angle() * aa.axis();
    Eigen::Matrix<double, 12, 1> e;
    e << th - th_ref, p - ref[k].p_W, w - ref[k].omega_W, v - ref[k].v_W;
    for (int j = 0; j < 12; ++j) cost += wk * o.weights[j] * e(j) * e(j);
  }
  return cost;
}

std::vector<Forces> StepForces(const StanceMpc& mpc) {
  std::vector<Forces> u(mpc.options().horizon_steps);
  for (int b = 0; b < mpc.options().blocks; ++b)
    for (int k = mpc.BlockStart(b); k < mpc.BlockStart(b + 1); ++k) u[k] = mpc.BlockForces(b);
  return u;
}

bool Feasible(const StanceMpcOptions& o, const StanceMask& contact, const Forces& f,
              double tol) {
  for (int i = 0; i < kNumLegs; ++i) {
    if (!contact[i]) {
      if (f[i].norm() > tol) return false;
      continue;
    }
    if (f[i].z() < o.fz_min - tol || f[i].z() > o.fz_max + tol) return false;
    if (std::abs(f[i].x()) > o.mu * f[i].z() + tol || std::abs(f[i].y()) > o.mu * f[i].z() + tol)
      return false;
  }
  return true;
}

TEST(StanceMpc, StandingRobotGetsAQuarterOfItsWeightPerFoot) {
  StanceMpcOptions o;
  StanceMpc mpc(kMass, kInertia, kG, o);
  StanceMpcState x0;
  x0.p_W = Eigen::Vector3d(0.0, 0.0, 0.25);
  const Forces feet = StandingFeet(0.25);
  std::vector<StanceMpcState> ref(o.horizon_steps, x0);
  std::vector<Forces> f_ref(o.horizon_steps);
  for (auto& f : f_ref) f.fill(Eigen::Vector3d(0.0, 0.0, kMass * kG / 4));
  StanceMask all{true, true, true, true};
  Forces out;
  ASSERT_EQ(mpc.Solve(x0, feet, all, ref.data(), f_ref.data(), &out), StanceMpcStatus::kOk);
  for (int i = 0; i < kNumLegs; ++i)
    EXPECT_LT((out[i] - Eigen::Vector3d(0.0, 0.0, kMass * kG / 4)).norm(), 1e-6) << i;
  // Without a force reference the cost alone still asks for the weight (α small).
  for (auto& f : f_ref) f.fill(Eigen::Vector3d::Zero());
  ASSERT_EQ(mpc.Solve(x0, feet, all, ref.data(), f_ref.data(), &out), StanceMpcStatus::kOk);
  double fz = 0.0;
  for (const auto& f : out) fz += f.z();
  EXPECT_NEAR(fz, kMass * kG, 0.02 * kMass * kG);
}

TEST(StanceMpc, ForcesAreOptimalForTheSimulatedCostAndFeasible) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0, with_active_bounds = 0;
  for (int trial = 0; trial < 40; ++trial) {
    StanceMpcOptions o;
    o.horizon_steps = 4 + trial % 9;
    o.blocks = 1 + trial % std::min(o.horizon_steps, 4);
    o.dt = 0.02 + 0.01 * (trial % 3);
    // Every other trial: its first 1-3 steps short (5-10 ms).
    if (trial % 2 == 1) {
      o.first_steps = std::min(o.horizon_steps, 1 + (trial / 2) % 3);
      o.first_dt = 0.005 + 0.0025 * (trial % 3);
    }
    StanceMpc mpc(kMass, kInertia, kG, o);
    double t_end = 0.0;
    for (int k = 0; k < o.horizon_steps; ++k) {
      t_end += k < o.first_steps ? o.first_dt : o.dt;
      ASSERT_NEAR(mpc.StepEndTime(k), t_end, 1e-15) << "trial " << trial << " step " << k;
    }
    StanceMask contact{};
    for (int i = 0; i < kNumLegs; ++i) contact[i] = ((trial + 1) >> i) & 1 || i == trial % 4;
    StanceMpcState x0;
    x0.R_WB = Eigen::AngleAxisd(0.6 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
                  .toRotationMatrix();
    x0.p_W = Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), 0.25 + 0.05 * u(rng));
    x0.omega_W = 2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    x0.v_W = Eigen::Vector3d(u(rng), u(rng), -1.5 + u(rng));
    Forces feet = StandingFeet(x0.p_W.z());
    for (auto& f : feet) f += 0.05 * Eigen::Vector3d(u(rng), u(rng), 0.0);
    std::vector<StanceMpcState> ref(o.horizon_steps);
    std::vector<Forces> f_ref(o.horizon_steps);
    for (int k = 0; k < o.horizon_steps; ++k) {
      ref[k].p_W = Eigen::Vector3d(0.0, 0.0, 0.25);
      ref[k].R_WB = Eigen::AngleAxisd(0.2 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      for (auto& f : f_ref[k]) f = Eigen::Vector3d(10.0 * u(rng), 10.0 * u(rng), 30.0 + 20.0 * u(rng));
    }
    Forces out;
    ASSERT_EQ(mpc.Solve(x0, feet, contact, ref.data(), f_ref.data(), &out), StanceMpcStatus::kOk)
        << "trial " << trial;
    const std::vector<Forces> best = StepForces(mpc);
    for (int b = 0; b < o.blocks; ++b)
      ASSERT_TRUE(Feasible(o, contact, mpc.BlockForces(b), 1e-7)) << "trial " << trial;
    for (int i = 0; i < kNumLegs; ++i) EXPECT_EQ(out[i], mpc.BlockForces(0)[i]);
    bool active = false;
    for (int b = 0; b < o.blocks; ++b)
      for (int i = 0; i < kNumLegs; ++i)
        if (contact[i]) {
          const Eigen::Vector3d& f = mpc.BlockForces(b)[i];
          active |= f.z() < o.fz_min + 1e-6 || std::abs(f.x()) > o.mu * f.z() - 1e-6 ||
                    std::abs(f.y()) > o.mu * f.z() - 1e-6;
        }
    with_active_bounds += active ? 1 : 0;
    const double j_best = SimulatedCost(o, x0, feet, contact, ref, f_ref, best);
    // Random feasible block-constant force sequences, and points on the segment towards them
    // (feasible: the set is convex).
    for (int s = 0; s < 30; ++s) {
      std::vector<Forces> other(o.horizon_steps);
      std::vector<Forces> blocks(o.blocks);
      for (auto& bf : blocks)
        for (int i = 0; i < kNumLegs; ++i) {
          const double fz = contact[i] ? 200.0 * (1.0 + u(rng)) : 0.0;
          bf[i] = Eigen::Vector3d(o.mu * fz * u(rng), o.mu * fz * u(rng), fz);
        }
      for (int b = 0; b < o.blocks; ++b)
        for (int k = mpc.BlockStart(b); k < mpc.BlockStart(b + 1); ++k) other[k] = blocks[b];
      for (double t : {1e-3, 1e-2, 0.1, 1.0}) {
        std::vector<Forces> mix(o.horizon_steps);
        for (int k = 0; k < o.horizon_steps; ++k)
          for (int i = 0; i < kNumLegs; ++i) mix[k][i] = (1.0 - t) * best[k][i] + t * other[k][i];
        const double j = SimulatedCost(o, x0, feet, contact, ref, f_ref, mix);
        EXPECT_GE(j, j_best - 1e-9 * (1.0 + std::abs(j_best)))
            << "trial " << trial << " sample " << s << " t " << t;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 4000);
  EXPECT_GE(with_active_bounds, 10) << "the trials must exercise the friction / normal bounds";
}

TEST(StanceMpc, NeverAsksAFootToPullAfterALargeTilt) {
  // Rolled 0.5 rad with a roll rate towards the ground, two feet down: the reference (level)
  // needs a roll moment a pseudo-inverse split would get from a pulling foot.
  StanceMpcOptions o;
  StanceMpc mpc(kMass, kInertia, kG, o);
  StanceMpcState x0;
  x0.R_WB = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  x0.p_W = Eigen::Vector3d(0.0, 0.0, 0.25);
  x0.omega_W = Eigen::Vector3d(2.0, 0.0, 0.0);
  StanceMask contact{true, false, true, false};
  const Forces feet = StandingFeet(0.25);
  std::vector<StanceMpcState> ref(o.horizon_steps);
  for (auto& r : ref) r.p_W = x0.p_W;
  std::vector<Forces> f_ref(o.horizon_steps);
  Forces out;
  ASSERT_EQ(mpc.Solve(x0, feet, contact, ref.data(), f_ref.data(), &out), StanceMpcStatus::kOk);
  EXPECT_TRUE(Feasible(o, contact, out, 1e-7));
  EXPECT_EQ(out[1], Eigen::Vector3d::Zero());
  EXPECT_EQ(out[3], Eigen::Vector3d::Zero());
  EXPECT_GT(out[0].z() + out[2].z(), 0.5 * kMass * kG);
}

TEST(StanceMpc, BadInputIsAStatusAndBadOptionsThrow) {
  StanceMpcOptions o;
  StanceMpc mpc(kMass, kInertia, kG, o);
  StanceMpcState x0;
  std::vector<StanceMpcState> ref(o.horizon_steps, x0);
  std::vector<Forces> f_ref(o.horizon_steps);
  for (auto& f : f_ref) f.fill(Eigen::Vector3d::Zero());
  const Forces feet = StandingFeet(0.25);
  Forces out;
  EXPECT_EQ(mpc.Solve(x0, feet, StanceMask{}, ref.data(), f_ref.data(), &out),
            StanceMpcStatus::kNoContact);
  StanceMpcState bad = x0;
  bad.v_W.x() = std::nan("");
  StanceMask all{true, true, true, true};
  EXPECT_EQ(mpc.Solve(bad, feet, all, ref.data(), f_ref.data(), &out),
            StanceMpcStatus::kInvalidInput);
  ref[3].p_W.z() = INFINITY;
  EXPECT_EQ(mpc.Solve(x0, feet, all, ref.data(), f_ref.data(), &out),
            StanceMpcStatus::kInvalidInput);
  for (const auto& f : out) EXPECT_EQ(f, Eigen::Vector3d::Zero());
  auto throws = [&](auto mutate) {
    StanceMpcOptions b;
    mutate(b);
    EXPECT_THROW(StanceMpc(kMass, kInertia, kG, b), common::ConfigError);
  };
  throws([](StanceMpcOptions& b) { b.horizon_steps = 0; });
  throws([](StanceMpcOptions& b) { b.horizon_steps = StanceMpc::kMaxSteps + 1; });
  throws([](StanceMpcOptions& b) { b.blocks = 11; });
  throws([](StanceMpcOptions& b) { b.dt = -0.01; });
  throws([](StanceMpcOptions& b) { b.first_steps = b.horizon_steps + 1; });
  throws([](StanceMpcOptions& b) { b.first_steps = -1; });
  throws([](StanceMpcOptions& b) {
    b.first_steps = 2;
    b.first_dt = 0.0;
  });
  throws([](StanceMpcOptions& b) { b.force_weight = 0.0; });
  throws([](StanceMpcOptions& b) { b.weights[4] = -1.0; });
  throws([](StanceMpcOptions& b) { b.fz_max = b.fz_min; });
  throws([](StanceMpcOptions& b) { b.mu = std::nan(""); });
  EXPECT_THROW(StanceMpc(-1.0, kInertia, kG, o), common::ConfigError);
  EXPECT_THROW(StanceMpc(kMass, Eigen::Matrix3d::Zero(), kG, o), common::ConfigError);
}

TEST(StanceMpc, SolveDoesNotAllocate) {
#if !LANDKIT_COUNT_MALLOC
  GTEST_SKIP() << "malloc counting disabled under AddressSanitizer";
#endif
  StanceMpcOptions o;
  StanceMpc mpc(kMass, kInertia, kG, o);
  StanceMpcState x0;
  x0.p_W = Eigen::Vector3d(0.0, 0.0, 0.25);
  x0.v_W = Eigen::Vector3d(0.5, -0.3, -1.0);
  std::vector<StanceMpcState> ref(o.horizon_steps, x0);
  std::vector<Forces> f_ref(o.horizon_steps);
  for (auto& f : f_ref) f.fill(Eigen::Vector3d(0.0, 0.0, 20.0));
  const Forces feet = StandingFeet(0.25);
  Forces out;
  long heap = 0;
  for (int mask = 0; mask < 16; ++mask) {
    StanceMask contact;
    for (int i = 0; i < kNumLegs; ++i) contact[i] = (mask >> i) & 1;
    test::g_heap_calls.store(0);
    test::t_counting = true;
    const StanceMpcStatus s = mpc.Solve(x0, feet, contact, ref.data(), f_ref.data(), &out);
    test::t_counting = false;
    heap += test::g_heap_calls.load();
    EXPECT_EQ(s, mask == 0 ? StanceMpcStatus::kNoContact : StanceMpcStatus::kOk) << mask;
  }
  EXPECT_EQ(heap, 0);
}

}  // namespace
}  // namespace landkit::solvers
