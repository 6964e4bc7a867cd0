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

template <std::size_t N>
void FillRandom(float (&a)[N], std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-30.0f, 30.0f);
  for (float& v : a) v = u(rng);
}

// `n` events per channel at 500 Hz (timestamps 2000 us apart from t0), random fields.
inline logs::MiniCheetahLog MakeRandomLog(int n, std::uint32_t seed, std::int64_t t0 = 1'700'000'000'000'000) {
  std::mt19937 rng(seed);
  logs::MiniCheetahLog log;
  for (int k = 0; k < n; ++k) {
    const std::int64_t ts = t0 + 2000 * k;
    logs::Stamped<leg_control_data_lcmt> d;
    d.timestamp_us = ts;
    FillRandom(d.msg.q, rng);
    FillRandom(d.msg.qd, rng);
    FillRandom(d.msg.p, rng);
    FillRandom(d.msg.v, rng);
    FillRandom(d.msg.tau_est, rng);
    log.leg_data.push_back(d);
    logs::Stamped<leg_control_command_lcmt> c;
    c.timestamp_us = ts;
    FillRandom(c.msg.tau_ff, rng);
    FillRandom(c.msg.f_ff, rng);
    FillRandom(c.msg.q_des, rng);
    FillRandom(c.msg.qd_des, rng);
    FillRandom(c.msg.p_des, rng);
    FillRandom(c.msg.v_des, rng);
    FillRandom(c.msg.kp_cartesian, rng);
    FillRandom(c.msg.kd_cartesian, rng);
    FillRandom(c.msg.kp_joint, rng);
    FillRandom(c.msg.kd_joint, rng);
    log.leg_command.push_back(c);
    logs::Stamped<state_estimator_lcmt> s;
    s.timestamp_us = ts;
    FillRandom(s.msg.p, rng);
    FillRandom(s.msg.vWorld, rng);
    FillRandom(s.msg.vBody, rng);
    FillRandom(s.msg.rpy, rng);
    FillRandom(s.msg.omegaBody, rng);
    FillRandom(s.msg.omegaWorld, rng);
    FillRandom(s.msg.quat, rng);
    log.estimator.push_back(s);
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
