#include "swarmsight/sim/report.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "swarmsight/sim/sim_world.hpp"
#include "test_util.hpp"

namespace swarmsight::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A short flight of line4 in "vio" and a fake "active" mode (estimates = truth
/// plus a little), so the report has real data.
ReportInput short_flight_report(SimWorld& world) {
  const auto offsets = world.controller().offsets();
  MetricsAccumulator vio(offsets, 0.5, 0.15, &world.forest());
  MetricsAccumulator active(offsets, 0.5, 0.15, &world.forest());
  while (world.time() < 20.0) {
    world.step(0.1);
    vio.add(world.time(), world.true_positions(), world.vio_positions());
    Positions near_truth = world.true_positions();
    for (auto& p : near_truth) p += Eigen::Vector3d(0.01, 0.0, 0.0);
    active.add(world.time(), world.true_positions(), near_truth);
  }
  ReportInput in;
  in.scenario = world.scenario().name();
  in.drones = static_cast<int>(world.num_drones());
  in.seed = world.scenario().header.seed;
  in.duration_s = world.time();
  in.distance_m = world.reference().s;
  in.forest = &world.forest();
  in.modes.push_back(make_mode_report("vio", vio));
  ModeReport a = make_mode_report("active", active);
  a.tasks = TaskCounts{10, 8, 1, 1, 7, 1};
  a.detections_used = 42;
  in.modes.push_back(a);
  return in;
}

class ReportWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // One directory per test: ctest runs the tests of this binary in parallel.
    dir_ = testing::out_dir(std::string("report_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  std::string dir_;
};

TEST_F(ReportWriterTest, WritesReportJsonWithEveryKey) {
  SimWorld world(load_scenario_file(testing::scenario_path("line4")));
  const ReportInput in = short_flight_report(world);
  ReportOptions opt;
  opt.plots = false;
  write_report(dir_, in, opt);
  const auto j = nlohmann::json::parse(read(fs::path(dir_) / "report.json"));
  for (const char* k : {"scenario", "drones", "seed", "duration_s", "distance_m", "modes"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["scenario"], "line4");
  EXPECT_EQ(j["drones"], 4);
  for (const char* mode : {"vio", "active"}) {
    const auto& m = j["modes"][mode];
    for (const char* k : {"rpe_paper_final", "rpe_paper_mean", "rpe_pair_mean_final", "rmse_m", "formation_error_m",
                          "min_separation_m", "collisions"})
      EXPECT_TRUE(m.contains(k)) << mode << "." << k;
    EXPECT_EQ(m["rmse_m"].size(), 4u);
  }
  const auto& tasks = j["modes"]["active"]["tasks"];
  for (const char* k : {"sent", "accepted", "rejected_safety", "rejected_visibility", "completed", "aborted"})
    EXPECT_TRUE(tasks.contains(k)) << k;
  EXPECT_EQ(tasks["rejected_visibility"], 1);
  EXPECT_EQ(j["modes"]["active"]["detections_used"], 42);
  EXPECT_FALSE(j["modes"]["vio"].contains("tasks"));
  EXPECT_GT(j["modes"]["vio"]["rpe_paper_final"].get<double>(), j["modes"]["active"]["rpe_paper_final"].get<double>());
}

TEST_F(ReportWriterTest, WritesRpeCsvOverTimeAndThePaperStyleSummary) {
  SimWorld world(load_scenario_file(testing::scenario_path("line4")));
  const ReportInput in = short_flight_report(world);
  ReportOptions opt;
  opt.plots = false;
  write_report(dir_, in, opt);
  const std::string csv = read(fs::path(dir_) / "rpe.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "mode,t,rpe_paper,rpe_pair_mean,formation_error");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 200);
  const std::string md = read(fs::path(dir_) / "summary.md");
  EXPECT_THAT(md, HasSubstr("| | vio | active |"));
  EXPECT_THAT(md, HasSubstr("| RMSE of drone 3 |"));
  EXPECT_THAT(md, HasSubstr("| tasks sent | - | 10 |"));
}

void expect_real_png(const fs::path& p) {
  ASSERT_TRUE(fs::exists(p)) << p;
  EXPECT_GT(fs::file_size(p), 10000u) << p;
  const cv::Mat img = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty()) << p << " does not decode as an image";
  EXPECT_GT(img.cols, 500);
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_GT(sd[0], 5.0) << p << " is (nearly) blank";
}

TEST_F(ReportWriterTest, DrawsRpeAndTrajectoryPlots) {
  ASSERT_TRUE(gnuplot_available()) << "gnuplot-nox is a build dependency (scripts/deps.txt)";
  SimWorld world(load_scenario_file(testing::scenario_path("line4")));
  const ReportFiles files = write_report(dir_, short_flight_report(world));
  EXPECT_TRUE(files.warnings.empty()) << files.warnings.front();
  expect_real_png(fs::path(dir_) / "rpe.png");
  expect_real_png(fs::path(dir_) / "trajectories.png");
  EXPECT_TRUE(fs::exists(fs::path(dir_) / "plots" / "trajectories.gp"));  // reproducible
}

TEST_F(ReportWriterTest, ModeNamesThatAreNotFileNamesStillPlot) {
  ASSERT_TRUE(gnuplot_available());
  SimWorld world(load_scenario_file(testing::scenario_path("line4")));
  ReportInput in = short_flight_report(world);
  in.modes[0].mode = "vio/raw 1";
  const ReportFiles files = write_report(dir_, in);
  EXPECT_TRUE(files.warnings.empty()) << files.warnings.front();
  EXPECT_TRUE(fs::exists(fs::path(dir_) / "plots" / "rpe_vio_raw_1.dat"));
  const auto j = nlohmann::json::parse(read(fs::path(dir_) / "report.json"));
  EXPECT_TRUE(j["modes"].contains("vio/raw 1"));
}

TEST_F(ReportWriterTest, MissingGnuplotIsAWarningNotAFailure) {
  SimWorld world(load_scenario_file(testing::scenario_path("line4")));
  ReportOptions opt;
  opt.gnuplot = "/nonexistent/gnuplot";
  const ReportFiles files = write_report(dir_, short_flight_report(world), opt);
  ASSERT_EQ(files.warnings.size(), 1u);
  EXPECT_THAT(files.warnings[0], HasSubstr("plots skipped"));
  EXPECT_TRUE(fs::exists(fs::path(dir_) / "report.json"));
}

TEST_F(ReportWriterTest, DrawsAHeatMap) {
  ASSERT_TRUE(gnuplot_available());
  const fs::path png = fs::path(dir_) / "robustness.png";
  const std::string err = write_heatmap_png(png.string(), "final RPE", "sigma_d [m]", "sigma_v [m]",
                                            {"0.1", "0.2", "0.3"}, {"0.01", "0.02"},
                                            {{0.1, 0.2, 0.3}, {0.4, 0.5, 0.9}}, "final RPE [m]");
  EXPECT_EQ(err, "");
  expect_real_png(png);
}

TEST_F(ReportWriterTest, HeatMapWithMismatchedSizesIsAnError) {
  const std::string err = write_heatmap_png(dir_ + "/h.png", "t", "x", "y", {"a", "b"}, {"c"}, {{1.0}});
  EXPECT_THAT(err, HasSubstr("a row has 1 values but there are 2 x labels"));
}

}  // namespace
}  // namespace swarmsight::sim
