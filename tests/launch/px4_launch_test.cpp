// `swarmsight launch --vio px4` (issue 20): the simulator plays a PX4 per drone
// (px4_msgs/VehicleOdometry in NED on /drone_<i>/fmu/out/vehicle_odometry) and
// every drone container runs px4_bridge, which gives the other components their
// ~/vio/odometry in ENU. The flight must come out as the nav_msgs one does
// (ModeOrderingOnShortLine4's assertions); the full-line4 comparison of RPEs is
// in docs/ros2.md.
#include <filesystem>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace swarmsight::testing {
namespace {

using namespace std::chrono_literals;

TEST(Px4Launch, ShortLine4FliesThroughPx4BridgeWithTheSameModeOrdering) {
  const std::string dir = temp_dir("px4_launch");
  const std::string out = dir + "/out";
  runtime::ProcessGroup group;
  // --fidelity ideal: a transport test; with the realistic default the forward
  // 5 m camera map rejects (nearly) every task and no detection happens
  // (docs/experiments.md, issue 14), which would leave nothing to measure here.
  const size_t l = group.spawn("launch",
                               {swarmsight_binary(), "launch", source_dir() + "/config/scenarios/test_line4_short.yaml",
                                "--mode", "all", "--seed", "1", "--speed", "8", "--vio", "px4", "--out", out,
                                "--domain", std::to_string(unique_domain()), "--fidelity", "ideal"},
                               {}, dir + "/launch.log");
  ASSERT_TRUE(wait_until(
      [&] {
        group.poll();
        return !group.children()[l].running;
      },
      200s, 50ms));
  const std::string log = read_file(dir + "/launch.log");
  ASSERT_EQ(group.children()[l].exit_code, 0) << log;
  const auto r = nlohmann::json::parse(read_file(out + "/report.json"));
  EXPECT_TRUE(r["failures"].empty()) << r["failures"].dump();
  const double vio = r["modes"]["vio"]["rpe_paper_final"], passive = r["modes"]["passive"]["rpe_paper_final"],
               active = r["modes"]["active"]["rpe_paper_final"];
  // Passive without a detection equals vio, up to PX4's float32 positions: the
  // corrected odometry the simulator flies on is the VIO rounded to float
  // (an ulp is 7.6e-6 m between 64 and 128 m; measured 5.7e-6 m on seed 1).
  EXPECT_GE(vio, passive - 2e-5) << log;
  EXPECT_GT(passive, active) << log;
  EXPECT_GT(r["modes"]["active"]["detections_used"].get<int>(), 0);
  EXPECT_GT(r["modes"]["active"]["tasks"]["completed"].get<int>(), 0);
  EXPECT_EQ(r["modes"]["active"]["collisions"], 0);
  // Every drone's VIO came through its px4_bridge (its summary at shutdown).
  for (int i = 0; i < 4; ++i) {
    const std::string d = read_file(out + "/active/drone_" + std::to_string(i) + ".log");
    std::smatch m;
    const std::regex re("summary drone_" + std::to_string(i) + " px4_bridge: odometry ([0-9]+)");
    ASSERT_TRUE(std::regex_search(d, m, re)) << d;
    EXPECT_GT(std::stol(m[1]), 500) << d;  // 30 s of VIO
  }
  std::printf("launch --vio px4, test_line4_short seed 1: rpe_paper_final vio %.3f passive %.3f active %.3f\n", vio,
              passive, active);
  runtime::clean_stale_shm();
}

}  // namespace
}  // namespace swarmsight::testing
