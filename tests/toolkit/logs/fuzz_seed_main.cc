// Writes the seed corpus of the LCM reader fuzzer into the directory given as argv[1]: a clean
// three-channel log, the same with garbage between events, and one with a foreign channel.
#include <cstdio>
#include <filesystem>
#include <vector>

#include "tests/toolkit/logs/test_logs.h"
#include "toolkit/logs/event_log.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path dir = argv[1];
  fs::create_directories(dir);
  landkit::logs::WriteMiniCheetahLog(dir / "clean.lcmlog", landkit::testing::MakeRandomLog(2, 7));
  std::vector<std::uint8_t> b = landkit::testing::ReadBytes(dir / "clean.lcmlog");
  std::vector<std::uint8_t> g(b.begin(), b.begin() + 300);
  for (int i = 0; i < 17; ++i) g.push_back(static_cast<std::uint8_t>(i * 37));
  g.insert(g.end(), b.begin() + 300, b.end());
  landkit::testing::WriteBytes(dir / "garbage.lcmlog", g);
  {
    landkit::logs::EventLogWriter w(dir / "foreign.lcmlog");
    const std::uint8_t payload[5] = {1, 2, 3, 4, 5};
    w.Write(10, "gamepad_lcmt", payload);
    w.Write(20, "leg_control_data", payload);
    w.Close();
  }
  return 0;
}
