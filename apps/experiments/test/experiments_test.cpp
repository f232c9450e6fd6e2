// The experiment runners on short flights: grid shape, determinism, files,
// bad input. (Whether the method meets its targets is closed_loop's and the
// 20-seed study's business, see docs/experiments.md.)
#include "swarmsight/experiments/experiments.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "swarmsight/sim/report.hpp"

namespace fs = std::filesystem;
using namespace swarmsight;
using namespace swarmsight::experiments;

namespace {

sim::Scenario short_line4() {
  sim::Scenario s = sim::load_scenario_file(std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/line4.yaml");
  s.flight.distance = 15.0;
  return s;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("swarmsight_experiments_test_" + name);
  fs::remove_all(d);
  return d;
}

void no_progress(const std::string&) {}

TEST(Robustness, GridIsRowMajorDeterministicAndWritten) {
  RobustnessOptions o;
  o.sigma_v = {0.0, 0.1};
  o.sigma_d = {0.05, 0.4};
  o.seeds = {3};
  const RobustnessResult a = run_robustness(short_line4(), o, no_progress);
  ASSERT_EQ(a.cells.size(), 4u);
  EXPECT_DOUBLE_EQ(a.cell(1, 0).sigma_v, 0.1);
  EXPECT_DOUBLE_EQ(a.cell(1, 0).sigma_d, 0.05);
  for (const auto& c : a.cells) {
    ASSERT_EQ(c.rpe_active.size(), 1u);
    ASSERT_EQ(c.rpe_vio.size(), 1u);
    EXPECT_TRUE(std::isfinite(c.mean_active()));
    EXPECT_GT(c.mean_vio(), 0.0);
  }
  // The vio baseline depends on sigma_v only.
  EXPECT_DOUBLE_EQ(a.cell(0, 0).mean_vio(), a.cell(0, 1).mean_vio());
  // Same inputs, same numbers, bit for bit (no threads, seeded).
  const RobustnessResult b = run_robustness(short_line4(), o, no_progress);
  for (std::size_t k = 0; k < a.cells.size(); ++k)
    EXPECT_EQ(a.cells[k].rpe_active[0], b.cells[k].rpe_active[0]) << "cell " << k;

  const fs::path d = fresh_dir("robustness");
  const auto warnings = write_robustness(d.string(), a);
  std::ifstream in(d / "robustness.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["cells"].size(), 4u);
  EXPECT_EQ(j["sigma_d_m"].size(), 2u);
  EXPECT_TRUE(fs::exists(d / "robustness.csv"));
  EXPECT_NE(robustness_markdown(a).find("| 0.10 m |"), std::string::npos);
  if (sim::gnuplot_available()) {
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    EXPECT_GT(fs::file_size(d / "robustness.png"), 1000u);
  }
  fs::remove_all(d);
}

TEST(Robustness, SweepsTheTurningDriftOfTheActiveFlight) {
  RobustnessOptions o;
  o.sigma_v = {0.0};
  o.sigma_d = {0.3};
  o.seeds = {1};
  o.with_vio_baseline = false;
  o.turn_drift = {0.0, 0.2};
  // A mapping camera that sees 8 m: with the default 5 m the safety check
  // rejects every task of this short flight, so nobody turns (docs/experiments.md).
  sim::Scenario s = short_line4();
  s.realism.map_range = 8.0;
  const RobustnessResult r = run_robustness(s, o, no_progress);
  ASSERT_EQ(r.turn_sweep.size(), 2u);
  EXPECT_DOUBLE_EQ(r.turn_sweep[1].turn_drift, 0.2);
  ASSERT_EQ(r.turn_sweep[0].rpe_active.size(), 1u);
  // The active drones turn, so 20 cm/rad changes their drift and the RPE.
  EXPECT_NE(r.turn_sweep[0].rpe_active[0], r.turn_sweep[1].rpe_active[0]);
  EXPECT_EQ(to_json(r)["turn_drift"].size(), 2u);
  EXPECT_NE(robustness_markdown(r).find("| 20.0 cm/rad |"), std::string::npos);
  o.turn_drift = {-0.1};
  EXPECT_THROW(run_robustness(short_line4(), o, no_progress), std::invalid_argument);
}

TEST(Robustness, RejectsBadGrids) {
  RobustnessOptions o;
  o.sigma_d = {};
  EXPECT_THROW(run_robustness(short_line4(), o, no_progress), std::invalid_argument);
  o = RobustnessOptions{};
  o.sigma_v = {-0.1};
  EXPECT_THROW(run_robustness(short_line4(), o, no_progress), std::invalid_argument);
  o = RobustnessOptions{};
  o.sigma_d = {0.0};
  EXPECT_THROW(run_robustness(short_line4(), o, no_progress), std::invalid_argument);
  o = RobustnessOptions{};
  o.seeds = {};
  EXPECT_THROW(run_robustness(short_line4(), o, no_progress), std::invalid_argument);
}

TEST(Robustness, CellsGiveTheSpreadOverTheirSeeds) {
  RobustnessOptions o;
  o.sigma_v = {0.0};
  o.sigma_d = {0.2};
  o.seeds = {1, 2};
  const RobustnessResult r = run_robustness(short_line4(), o, no_progress);
  ASSERT_EQ(r.cells.size(), 1u);
  const RobustnessCell& c = r.cells[0];
  ASSERT_EQ(c.rpe_active.size(), 2u);
  ASSERT_NE(c.rpe_active[0], c.rpe_active[1]) << "two seeds must differ for the spread to be a test";
  EXPECT_NEAR(c.spread_active(), 0.5 * std::abs(c.rpe_active[0] - c.rpe_active[1]), 1e-12);
  EXPECT_NEAR(to_json(r)["cells"][0]["spread_active"].get<double>(), c.spread_active(), 1e-12);
  const std::string md = robustness_markdown(r);
  char cell[64];
  std::snprintf(cell, sizeof cell, "%.3f ± %.3f", c.mean_active(), c.spread_active());
  EXPECT_NE(md.find(cell), std::string::npos) << md;
}

TEST(Seeds, ReductionAndFiles) {
  // The study's bookkeeping with the ideal sensors, where the active drones
  // surely turn and detect (the realistic default is measured, not tested here).
  sim::Scenario scenario = short_line4();
  scenario.header.fidelity = "ideal";
  const SeedStudy s = run_seeds(scenario, {1, 2}, 0.0, true, 0.0, no_progress);
  ASSERT_EQ(s.runs.size(), 2u);
  for (const auto& r : s.runs) {
    EXPECT_GT(r.rpe_vio, 0.0);
    EXPECT_TRUE(std::isfinite(r.rpe_passive));
    EXPECT_TRUE(std::isfinite(r.rpe_omni));
    EXPECT_GT(r.mean_rpe_omni, 0.0);
    EXPECT_GT(r.detections_active, 0);
    EXPECT_EQ(r.series_omni.size(), r.t_s.size());
    EXPECT_EQ(r.rmse_active.size(), 4u);
    EXPECT_NEAR(r.reduction(), 1.0 - r.rpe_active / r.rpe_vio, 1e-12);
  }
  EXPECT_LE(s.min_reduction(), s.runs[0].reduction());
  const fs::path d = fresh_dir("seeds");
  write_seeds(d.string(), s);
  std::ifstream in(d / "seeds.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["runs"].size(), 2u);
  EXPECT_NEAR(j["mean_reduction"].get<double>(), s.mean_reduction(), 1e-12);
  const ModeStats omni = s.stats("omni");
  EXPECT_NEAR(omni.mean, 0.5 * (s.runs[0].rpe_omni + s.runs[1].rpe_omni), 1e-12);
  EXPECT_NEAR(omni.worst, std::max(s.runs[0].rpe_omni, s.runs[1].rpe_omni), 1e-12);
  EXPECT_NEAR(omni.spread, 0.5 * std::abs(s.runs[0].rpe_omni - s.runs[1].rpe_omni), 1e-12);
  EXPECT_NEAR(j["modes"]["omni"]["final_mean"].get<double>(), omni.mean, 1e-12);
  EXPECT_TRUE(j["runs"][0].contains("association_error_rate_active"));
  // The paper's per-drone RMSE table: per drone, over the seeds.
  for (const char* mode : {"vio", "active", "omni"}) {
    const std::vector<ModeStats> per = s.rmse_stats(mode);
    ASSERT_EQ(per.size(), 4u) << mode;
    ASSERT_EQ(j["rmse_per_drone"][mode].size(), 4u) << mode;
    for (std::size_t i = 0; i < 4; ++i) {
      const auto& r0 = s.runs[0];
      const auto& r1 = s.runs[1];
      const double x0 = std::string(mode) == "vio"      ? r0.rmse_vio[i]
                        : std::string(mode) == "active" ? r0.rmse_active[i]
                                                        : r0.rmse_omni[i];
      const double x1 = std::string(mode) == "vio"      ? r1.rmse_vio[i]
                        : std::string(mode) == "active" ? r1.rmse_active[i]
                                                        : r1.rmse_omni[i];
      EXPECT_NEAR(per[i].mean, 0.5 * (x0 + x1), 1e-12) << mode << " drone " << i;
      EXPECT_NEAR(per[i].spread, 0.5 * std::abs(x0 - x1), 1e-12) << mode << " drone " << i;
      EXPECT_NEAR(per[i].worst, std::max(x0, x1), 1e-12) << mode << " drone " << i;
      EXPECT_NEAR(j["rmse_per_drone"][mode][i]["mean"].get<double>(), per[i].mean, 1e-12);
    }
  }
  EXPECT_NE(s.rmse_stats("active")[0].mean, s.rmse_stats("vio")[0].mean) << "the method changes the RMSE";
  EXPECT_THROW(s.rmse_stats("passive"), std::invalid_argument);
  // The flight's true path per drone, as the paper's "Traj Length": ~15 m here.
  EXPECT_NEAR(s.mean_path_length(), 15.0, 2.0);
  EXPECT_NEAR(j["mean_path_length_m"].get<double>(), s.mean_path_length(), 1e-12);
  const std::string md = seeds_markdown(s);
  EXPECT_NE(md.find("Per-drone RMSE"), std::string::npos) << md;
  char row[96];
  std::snprintf(row, sizeof row, "| 0 | %.3f ± %.3f | %.3f ± %.3f |", s.rmse_stats("vio")[0].mean,
                s.rmse_stats("vio")[0].spread, s.rmse_stats("active")[0].mean, s.rmse_stats("active")[0].spread);
  EXPECT_NE(md.find(row), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(d / "rpe_over_time.dat"));
  if (sim::gnuplot_available()) EXPECT_GT(fs::file_size(d / "rpe_over_time.png"), 1000u);
  fs::remove_all(d);
}

TEST(Threshold, SharesBaselinesAndChangesTheActiveRun) {
  const ThresholdStudy t = run_threshold(short_line4(), {0.05, 5.0}, {1}, 0.0, no_progress);
  ASSERT_EQ(t.studies.size(), 2u);
  EXPECT_EQ(t.studies[0].runs[0].rpe_vio, t.studies[1].runs[0].rpe_vio);
  // 5 m² is never reached on a 15 m flight: no task at all, unlike 0.05 m².
  EXPECT_EQ(t.studies[1].runs[0].tasks_sent, 0);
  EXPECT_GT(t.studies[0].runs[0].tasks_sent, 0);
  EXPECT_THROW(run_threshold(short_line4(), {0.0}, {1}, 0.0, no_progress), std::invalid_argument);
  EXPECT_NE(threshold_markdown(t).find("| 5.00 |"), std::string::npos);
}

TEST(Scalability, RowsPerSizeWithDenseOnlyUpToItsLimit) {
  ScalabilityOptions o;
  o.sizes = {4, 30};
  o.dense_max_n = 10;
  o.min_time_s = 0.002;
  const ScalabilityResult r = run_scalability(o, no_progress);
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_GT(r.rows[0].filter_update_us, 0.0);
  EXPECT_GT(r.rows[0].dense_update_us, 0.0);
  EXPECT_LT(r.rows[1].dense_update_us, 0.0);  // n = 30 > dense_max_n: not measured
  EXPECT_GT(r.rows[1].planner_all_us, 0.0);
  EXPECT_GT(r.rows[1].planner_spread_us, 0.0);
  o.sizes = {1};
  EXPECT_THROW(run_scalability(o, no_progress), std::invalid_argument);
  const fs::path d = fresh_dir("scalability");
  write_scalability(d.string(), r);
  EXPECT_TRUE(fs::exists(d / "scalability.json"));
  if (sim::gnuplot_available()) EXPECT_GT(fs::file_size(d / "scalability.png"), 1000u);
  fs::remove_all(d);
}

}  // namespace
