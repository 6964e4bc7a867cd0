// Shared helpers of the LCM log tests: seeded random Mini Cheetah messages, a small clean log
// and byte-level access to log files (to corrupt them on purpose).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "toolkit/logs/mini_cheetah_log.h"

namespace landkit::testing {

// Fills each float array with uniform values in [-30, 30], in the order given.
template <typename... Arrays>
void FillRandom(std::mt19937& rng, Arrays&... arrays) {
  std::uniform_real_distribution<float> u(-30.0f, 30.0f);
  const auto fill = [&](auto& a) {
    for (float& v : a) v = u(rng);
  };
  (fill(arrays), ...);
}

// `n` events per channel at 500 Hz (timestamps 2000 us apart from t0), random fields.
inline logs::MiniCheetahLog MakeRandomLog(int n, std::uint32_t seed, std::int64_t t0 = 1'700'000'000'000'000) {
  std::mt19937 rng(seed);
  logs::MiniCheetahLog log;
  for (int k = 0; k < n; ++k) {
    const std::int64_t ts = t0 + 2000 * k;
    leg_control_data_lcmt d;
    FillRandom(rng, d.q, d.qd, d.p, d.v, d.tau_est);
    log.leg_data.push_back({ts, d});
    leg_control_command_lcmt c;
    FillRandom(rng, c.tau_ff, c.f_ff, c.q_des, c.qd_des, c.p_des, c.v_des, c.kp_cartesian,
               c.kd_cartesian, c.kp_joint, c.kd_joint);
    log.leg_command.push_back({ts, c});
    state_estimator_lcmt s;
    FillRandom(rng, s.p, s.vWorld, s.vBody, s.rpy, s.omegaBody, s.omegaWorld, s.quat);
    log.estimator.push_back({ts, s});
  }
  log.t0_us = t0;
  return log;
}

inline std::vector<std::uint8_t> ReadBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

inline void WriteBytes(const std::filesystem::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

}  // namespace landkit::testing
