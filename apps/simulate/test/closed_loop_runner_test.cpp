// The in-process closed loop with the real filter, planner and executor: a
// short line4 flight in the three modes, same seed.
#include <filesystem>
#include <fstream>
#include <iterator>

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

// The runner's mechanics with the ideal sensors (the realistic default is
// measured by `experiment seeds`: on this short flight its active drones get
// every task rejected for safety, docs/experiments.md).
TEST(ClosedLoopRunner, ActiveBeatsVioAndPassiveIsNoWorseOnShortLine4) {
  const fs::path dir = fs::temp_directory_path() / "swarmsight_closed_loop_runner_test";
  fs::remove_all(dir);
  RunOptions opt;
  std::vector<std::string> progress;
  opt.progress = [&](const std::string& l) { progress.push_back(l); };
  sim::Scenario s = short_line4();
  s.header.fidelity = "ideal";
  const SimulateResult r = simulate(s, {Mode::kVio, Mode::kPassive, Mode::kActive}, dir.string(), opt);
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

// Issue 14: `fidelity: ideal` keeps the earlier model. The file was written by
// `simulate config/scenarios/line4.yaml --seed 3` (closed_loop::simulate_main)
// built from 6880c9f, before the fidelity switch existed (vio 22.882 m,
// passive 22.882 m, active 1.957 m final paper-RPE). The filter then used the
// per-sample distance rule and no VIO noise in S (issue 14 item 1 changed the
// defaults), so this run sets that rule: the folder move (issue 13), the
// fidelity switch and the filter's new code all leave it byte for byte.
TEST(ClosedLoopRunner, IdealFidelityReproducesTheEarlierRpeCsvByteForByte) {
  sim::Scenario s = sim::load_scenario_file(std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/line4.yaml");
  s.header.seed = 3;
  s.header.fidelity = "ideal";
  const fs::path dir = fs::temp_directory_path() / "swarmsight_closed_loop_ideal_test";
  fs::remove_all(dir);
  RunOptions opt;
  opt.progress = [](const std::string&) {};
  estimation::DriftFilterParams earlier;
  earlier.distance_smoothing_s = 0.0;
  earlier.distance_step = 0.0;
  earlier.vio_position_noise = {0.0, 0.0, 0.0};
  earlier.vio_attitude_noise = 0.0;
  opt.filter = earlier;
  simulate(s, {Mode::kVio, Mode::kPassive, Mode::kActive}, dir.string(), opt);
  auto read = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string before =
      read(fs::path(SWARMSIGHT_SOURCE_DIR) / "apps/simulate/test/data/line4_seed3_ideal_rpe.csv");
  ASSERT_GT(before.size(), 1000u);
  EXPECT_TRUE(read(dir / "rpe.csv") == before) << "rpe.csv of fidelity ideal differs from the earlier build's";
  fs::remove_all(dir);
}

// The realistic default: anonymous detections through the leader's
// association, scored against the truth; own maps; omni as the upper bound.
TEST(ClosedLoopRunner, RealisticFidelityAssociatesAnonymousDetectionsAndReportsTheScore) {
  sim::Scenario s = short_line4();
  ASSERT_EQ(s.header.fidelity, "realistic");
  RunOptions opt;
  opt.progress = [](const std::string&) {};
  const sim::ModeReport active = run_mode(s, Mode::kActive, opt);
  const sim::ModeReport omni = run_mode(s, Mode::kOmni, opt);
  // omni must associate detections; so must the active flight, whose tasks
  // fit its own 5 m map since the executor counts only the part of a turn
  // that no longer sees the path ahead as blind (forward_view_half_angle;
  // before it nearly every task was rejected for safety: docs/experiments.md).
  ASSERT_TRUE(omni.extra.contains("association"));
  EXPECT_GT(omni.extra["association"]["applied"].get<std::int64_t>(), 0);
  EXPECT_GT(omni.extra["detector"]["detected"].get<std::int64_t>(), 0);
  for (const sim::ModeReport* m : {&active, &omni}) {
    ASSERT_TRUE(m->extra.contains("association")) << m->mode;
    const auto& a = m->extra["association"];
    EXPECT_EQ(a["applied"].get<std::int64_t>(), *m->detections_used) << m->mode;
    EXPECT_GE(a["wrong"].get<std::int64_t>(), a["false_positives_applied"].get<std::int64_t>());
    if (a["applied"].get<std::int64_t>() > 0)
      EXPECT_NEAR(a["error_rate"].get<double>(),
                  static_cast<double>(a["wrong"].get<std::int64_t>()) / a["applied"].get<double>(), 1e-12);
    EXPECT_EQ(m->extra["fidelity"], "realistic");
    EXPECT_EQ(m->summary.collisions(), 0) << m->mode;
  }
  EXPECT_GT(active.extra["map_inserts"].get<std::int64_t>(), 0);
  ASSERT_TRUE(active.tasks.has_value());
  EXPECT_GT(active.tasks->sent, 0);
  EXPECT_GT(active.tasks->completed, 0);
  EXPECT_GT(active.tasks->completed, active.tasks->rejected_safety);
  EXPECT_GT(active.extra["association"]["applied"].get<std::int64_t>(), 0);
  // What the safety check protects: every drone could always brake to a stop inside its own map.
  EXPECT_GT(active.extra["cannot_stop_in_known_map"]["of"].get<std::int64_t>(), 0);
  EXPECT_EQ(active.extra["cannot_stop_in_known_map"]["ticks"].get<std::int64_t>(), 0);
  EXPECT_FALSE(omni.tasks.has_value());
  // omni sees every pair in range whatever the yaw: more detections than the active flight.
  EXPECT_GT(*omni.detections_used, *active.detections_used);
  // Deterministic for the seed.
  EXPECT_EQ(run_mode(s, Mode::kActive, opt).summary.rpe_paper_final, active.summary.rpe_paper_final);
}

TEST(ClosedLoopRunner, UnknownModeNameIsAnError) {
  EXPECT_EQ(mode_from_string("omni"), Mode::kOmni);
  EXPECT_EQ(mode_from_string("active"), Mode::kActive);
  EXPECT_THROW(mode_from_string("fast"), std::invalid_argument);
}

}  // namespace
}  // namespace swarmsight::closed_loop
