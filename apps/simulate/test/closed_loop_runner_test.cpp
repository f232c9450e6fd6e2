// The in-process closed loop with the real filter, planner and executor: a
// short line4 flight in the three modes, same seed.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "swarmsight/closed_loop/closed_loop.hpp"

namespace swarmsight::closed_loop {
namespace {

namespace fs = std::filesystem;

sim::Scenario short_line4() {
  sim::Scenario s = sim::load_scenario_file(std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/line4.yaml");
  s.flight.distance = 30.0;
  s.header.seed = 1;
  return s;
}

TEST(ClosedLoopRunner, ActiveBeatsVioAndPassiveIsNoWorseOnShortLine4) {
  const fs::path dir = fs::temp_directory_path() / "swarmsight_closed_loop_runner_test";
  fs::remove_all(dir);
  RunOptions opt;
  std::vector<std::string> progress;
  opt.progress = [&](const std::string& l) { progress.push_back(l); };
  const SimulateResult r = simulate(short_line4(), {Mode::kVio, Mode::kPassive, Mode::kActive}, dir.string(), opt);
  ASSERT_EQ(r.input.modes.size(), 3u);
  const auto& vio = r.input.modes[0];
  const auto& passive = r.input.modes[1];
  const auto& active = r.input.modes[2];
  EXPECT_EQ(vio.mode, "vio");
  EXPECT_FALSE(vio.detections_used.has_value());
  EXPECT_LE(passive.summary.rpe_paper_final, vio.summary.rpe_paper_final);
  EXPECT_LT(active.summary.rpe_paper_final, vio.summary.rpe_paper_final)
      << "vio " << vio.summary.rpe_paper_final << " active " << active.summary.rpe_paper_final;
  EXPECT_EQ(active.summary.collisions(), 0);
  ASSERT_TRUE(active.tasks.has_value());
  EXPECT_GT(active.tasks->sent, 0);
  EXPECT_GT(active.tasks->completed, 0);
  ASSERT_TRUE(active.detections_used.has_value());
  EXPECT_GT(*active.detections_used, 0);
  EXPECT_GE(progress.size(), 6u);  // 3 modes x (t = 0, 10, 20 s ...) + done lines

  for (const char* f : {"report.json", "rpe.csv", "summary.md"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  std::ifstream in(dir / "report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* key : {"sent", "accepted", "rejected_safety", "rejected_visibility", "completed", "aborted"})
    EXPECT_TRUE(j.dump().find(std::string("\"") + key + "\"") != std::string::npos) << key;
  EXPECT_NE(j.dump().find("detections_used"), std::string::npos);
  if (sim::gnuplot_available()) {
    EXPECT_TRUE(fs::exists(dir / "rpe.png"));
    EXPECT_TRUE(fs::exists(dir / "trajectories.png"));
  }
}

TEST(ClosedLoopRunner, UnknownModeNameIsAnError) {
  EXPECT_EQ(mode_from_string("active"), Mode::kActive);
  EXPECT_THROW(mode_from_string("fast"), std::invalid_argument);
}

}  // namespace
}  // namespace swarmsight::closed_loop
