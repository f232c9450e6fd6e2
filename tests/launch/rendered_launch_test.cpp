// `swarmsight launch --perception rendered`: a launched active flight where
// camera_sim renders depth + gray per drone (its own sim-time container) and
// each drone's drone_detector finds the other drones in the images; the
// filter must use those detections and the observation tasks must complete.
// Before the launch plan gave the camera the obstacle range and the mapper
// cleared free space for no-return pixels and around the drone's own body,
// every task was rejected for safety, so no drone ever turned to look at
// another and the detectors found nothing (docs/perception.md, "Rendered
// perception in a launched flight").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace swarmsight::testing {
namespace {

using namespace std::chrono_literals;

TEST(RenderedLaunch, ShortActiveFlightUsesRenderedDetectionsAndCompletesTasks) {
  const std::string dir = temp_dir("rendered_launch");
  const std::string out = dir + "/out";
  runtime::ProcessGroup group;
  // 20 s of sim time at 1x: the first tasks are sent after ~8 s.
  const size_t l = group.spawn("launch",
                               {swarmsight_binary(), "launch", source_dir() + "/config/scenarios/test_line4_short.yaml",
                                "--mode", "active", "--perception", "rendered", "--seed", "1", "--speed", "1",
                                "--duration", "20", "--out", out, "--domain", std::to_string(unique_domain())},
                               {}, dir + "/launch.log");
  int rc = 999;
  if (wait_until([&] {
        group.poll();
        return !group.children()[l].running;
      }, 55s, 100ms)) {
    const auto& c = group.children()[l];
    rc = c.term_signal ? -c.term_signal : c.exit_code;
  }
  group.stop_all(std::chrono::seconds(5));
  runtime::clean_stale_shm();
  const std::string log = read_file(dir + "/launch.log");
  ASSERT_EQ(rc, 0) << log;
  ASSERT_TRUE(std::filesystem::exists(out + "/report.json")) << log;
  const auto report = nlohmann::json::parse(read_file(out + "/report.json"));
  EXPECT_TRUE(report["failures"].empty()) << report["failures"].dump();
  const auto& a = report["modes"]["active"];
  EXPECT_GT(a["detections_used"].get<int>(), 0) << log;
  EXPECT_GT(a["tasks"]["completed"].get<int>(), 0) << a["tasks"].dump() << "\n" << log;
  EXPECT_EQ(a["collisions"].get<int>(), 0);
  EXPECT_TRUE(std::isfinite(a["rpe_paper_final"].get<double>()));
  // The detector ran on images in every drone container.
  for (int i = 0; i < 4; ++i) {
    const std::string dl = read_file(out + "/active/drone_" + std::to_string(i) + ".log");
    EXPECT_NE(dl.find("drone_detector: classical:"), std::string::npos) << "drone " << i;
  }
  std::printf("rendered test_line4_short active 20 s: detections used %d, tasks %s, final RPE %.3f m\n",
              a["detections_used"].get<int>(), a["tasks"].dump().c_str(), a["rpe_paper_final"].get<double>());
}

}  // namespace
}  // namespace swarmsight::testing
