// The world_sim flight without DDS: sim::WorldSimRun driven by a synthetic
// wall clock, its outputs recorded by a fake.
#include "swarmsight/sim/world_sim_run.hpp"

#include <cmath>
#include <limits>
#include <map>

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

namespace ss = swarmsight::sim;

namespace {

/// Records what the run sends; readers are "missing" until ready = true.
class FakeOutputs : public ss::WorldSimOutputs {
 public:
  bool ready = false;
  std::vector<double> clock_stamps;
  std::vector<std::pair<ss::VioSample, double>> vio_sent;
  std::size_t truths = 0, detection_frames = 0, paths = 0, clouds = 0;

  void clock(double t) override { clock_stamps.push_back(t); }
  void vio(const ss::VioSample& v, double stamp) override { vio_sent.emplace_back(v, stamp); }
  void truth(uint32_t, const ss::DroneTruth&, double, uint64_t, double) override { ++truths; }
  void detections(uint32_t, double, uint64_t, const std::vector<std::pair<uint32_t, Eigen::Vector3d>>&,
                  double) override {
    ++detection_frames;
  }
  void path(std::size_t, const std::vector<ss::TrajectorySample>&, const Eigen::Vector3d&, double, double) override {
    ++paths;
  }
  void cloud(std::size_t, const std::vector<Eigen::Vector3d>&, double) override { ++clouds; }
  bool has_cloud(std::size_t) const override { return true; }
  std::string missing_readers() const override { return ready ? "" : "no VIO reader of drone 0; "; }
};

ss::WorldSimParams pair_params(const std::string& mode) {
  ss::WorldSimParams p;
  p.scenario = std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/test_pair_short.yaml";
  p.mode = mode;
  p.wait_for_swarm = false;  // no drone containers here: fly once the (fake) readers are there
  p.speed = 4.0;
  p.progress_period_s = 0.0;
  return p;
}

std::shared_ptr<spdlog::logger> quiet() {
  return std::make_shared<spdlog::logger>("world_sim_run_test", std::make_shared<spdlog::sinks::null_sink_mt>());
}

struct Flight {
  explicit Flight(const ss::WorldSimParams& p) : run(p, ss::load_world_scenario(p, "test"), out, quiet()) {}
  /// Ticks every 5 ms of wall time until `done`, for at most `max_s` [s] of wall time.
  template <class Done>
  void tick_until(Done done, double max_s = 60.0) {
    for (const double end = wall + max_s; wall < end && !done(); wall += 0.005) run.tick(wall);
  }
  FakeOutputs out;
  ss::WorldSimRun run;
  double wall = 100.0;  // any steady-clock origin
};

}  // namespace

TEST(WorldSimRun, WaitsForTheReadersThenFliesDrainsAndReports) {
  Flight f(pair_params("passive"));
  f.tick_until([] { return false; }, 1.0);  // 1 s of wall time without readers
  EXPECT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kWaiting);
  ASSERT_FALSE(f.out.clock_stamps.empty());
  EXPECT_EQ(f.out.clock_stamps.back(), 0.0) << "the clock stays at 0 until the readers are there";
  EXPECT_TRUE(f.out.vio_sent.empty());

  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kDone; });
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kDone);
  // The clock never runs backwards, and runs on for the drain after the 3 s flight.
  for (std::size_t k = 1; k < f.out.clock_stamps.size(); ++k)
    ASSERT_GE(f.out.clock_stamps[k], f.out.clock_stamps[k - 1]) << "clock sample " << k;
  const nlohmann::json& r = f.run.result();
  ASSERT_TRUE(r.contains("extra") && r["extra"].contains("world_sim")) << r.dump();
  const nlohmann::json& ws = r["extra"]["world_sim"];
  EXPECT_EQ(r["mode"], "passive");
  const double sim_time = ws["sim_time_s"].get<double>();
  EXPECT_NEAR(sim_time, 3.0, 0.01);
  EXPECT_NEAR(f.out.clock_stamps.back(), ws["preflight_clock_s"].get<double>() + sim_time + 1.5, 0.01);
  EXPECT_EQ(r["summary"]["samples"], 31) << "metrics at 10 Hz over 3 s";
  // 200 Hz VIO for both drones over the flight (plus pre-flight samples); 15 Hz detection frames per drone.
  EXPECT_GE(f.out.vio_sent.size(), 2u * 200u * 3u);
  EXPECT_NEAR(static_cast<double>(f.out.detection_frames), 2.0 * 15.0 * 3.0, 4.0);
  EXPECT_EQ(f.out.paths, 0u) << "paths and clouds are for the active mode";
  EXPECT_GT(f.out.truths, 0u);
}

TEST(WorldSimRun, CorrectedOdometryMatchesTheVioSampleItCorrects) {
  Flight f(pair_params("passive"));
  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kFlying && f.out.vio_sent.size() > 50; });
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kFlying);
  const auto [v, stamp] = f.out.vio_sent.back();
  const Eigen::Vector3d drift(0.3, -0.2, 0.1);
  EXPECT_EQ(f.run.on_corrected(v.drone, stamp, v.p_W - drift), "");
  EXPECT_EQ(f.run.counters().corrections, 1u);
  // The stamp as the wire carries it back (whole ns) still matches.
  EXPECT_EQ(f.run.on_corrected(v.drone, std::floor(stamp * 1e9) * 1e-9, v.p_W), "");
  EXPECT_EQ(f.run.on_corrected(v.drone, stamp + 1e-3, v.p_W), "correction_unmatched");
  EXPECT_EQ(f.run.on_corrected(v.drone, stamp - 10.0, v.p_W), "correction_unmatched");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(f.run.on_corrected(v.drone, stamp, Eigen::Vector3d(nan, 0, 0)), "bad_odometry");
  EXPECT_EQ(f.run.on_corrected(7, stamp, v.p_W), "unknown_drone");
  EXPECT_EQ(f.run.on_corrected(v.drone, stamp, Eigen::Vector3d(1e300, 0, 0)), "bad_odometry") << "finite but absurd";
  EXPECT_EQ(f.run.counters().corrections, 2u);
}

TEST(WorldSimRun, RefusesBadYawCommandsAndCountsGoodOnes) {
  Flight f(pair_params("active"));
  EXPECT_EQ(f.run.on_yaw(0, 0.5, 1), "") << "before the flight: ignored, not an error";
  EXPECT_EQ(f.run.counters().yaw_commands, 0u);
  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kFlying; });
  EXPECT_EQ(f.run.on_yaw(0, std::numeric_limits<double>::infinity(), 1), "bad_yaw_command");
  EXPECT_EQ(f.run.on_yaw(-1, 0.5, 1), "unknown_drone");
  EXPECT_EQ(f.run.on_yaw(1, 0.5, 3), "");
  EXPECT_EQ(f.run.on_yaw(1, 0.0, 0), "");
  EXPECT_EQ(f.run.counters().yaw_commands, 2u);
  f.tick_until([&] { return f.out.paths > 0 && f.out.clouds > 0; }, 2.0);
  EXPECT_GT(f.out.paths, 0u) << "active mode sends planned paths";
  EXPECT_GT(f.out.clouds, 0u) << "and obstacle clouds";
}

TEST(WorldSimRun, ASwarmThatNeverComesUpEndsWithAnErrorResult) {
  ss::WorldSimParams p = pair_params("passive");
  p.start_timeout_s = 2.0;
  Flight f(p);
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kDone; }, 5.0);
  ASSERT_EQ(f.run.phase(), ss::WorldSimRun::Phase::kDone);
  ASSERT_TRUE(f.run.result().contains("error")) << f.run.result().dump();
  EXPECT_NE(f.run.result()["error"].get<std::string>().find("no VIO reader of drone 0"), std::string::npos)
      << "the error says what was missing";
}

TEST(WorldSimRun, TaskStatusesBeforeTheFlightAreNotCounted) {
  Flight f(pair_params("active"));
  EXPECT_EQ(f.run.on_task_status(1, 1, 200, 0), "") << "pre-flight: ignored";
  f.out.ready = true;
  f.tick_until([&] { return f.run.phase() == ss::WorldSimRun::Phase::kFlying; });
  f.run.on_task(1, 5);
  EXPECT_EQ(f.run.on_task_status(1, 5, 200, 0), "bad_task_status");
}
