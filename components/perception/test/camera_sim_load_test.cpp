// Load measurement (ctest -L stress): the simulator container renders 4
// cameras (4 camera_sim instances, line4's forest) at 15 Hz of sim time
// advanced in real time, while 4 drone containers run drone_detector on the
// images. Prints each camera's measured render and frame times and checks
// that every camera keeps its rate (>= 90% of the frames) on this machine.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "container_test.hpp"

namespace swarmsight {
namespace {

using namespace std::chrono_literals;
using swarmsight_msgs::msg::ComponentStatus;
using swarmsight_msgs::msg::DroneState;

constexpr uint32_t kSimId = 100;
constexpr int kDrones = 4;
const std::string kLine4 = std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/line4.yaml";

int64_t counter(const std::vector<ComponentStatus>& v, uint32_t drone, const std::string& component,
                const std::string& name) {
  for (auto it = v.rbegin(); it != v.rend(); ++it) {
    if (it->drone_id() != drone || it->component_name() != component) continue;
    for (size_t i = 0; i < it->counter_names().size(); ++i)
      if (it->counter_names()[i] == name) return static_cast<int64_t>(it->counter_values()[i]);
    return -1;
  }
  return -1;
}

class CameraSimLoad : public testing::ContainerTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(CameraSimLoad, FourCamerasAt15HzWithFourDetectorsKeepTheirRate) {
  const std::string dds = std::string("dds: {transport: ") + GetParam() + "}\n";
  std::string sim = "container: {use_sim_time: true, status_period_s: 0.5}\n" + dds + "components:\n";
  for (int i = 0; i < kDrones; ++i)
    sim += "  - component: camera_sim\n    name: camera_sim_" + std::to_string(i) +
           "\n    dedicated_thread: true\n    params: {drone: " + std::to_string(i) + ", scenario: " + kLine4 +
           "}\n";
  start_drone(kSimId, write_config("sim.yaml", sim));
  for (int i = 0; i < kDrones; ++i)
    start_drone(static_cast<uint32_t>(i),
                write_config("drone_" + std::to_string(i) + ".yaml",
                             "container: {use_sim_time: true, status_period_s: 0.5}\n" + dds +
                             "components:\n  - component: drone_detector\n    dedicated_thread: true\n"));
  testing::TestParticipant tp;
  testing::Injector<rosgraph_msgs::msg::Clock> clock(tp, runtime::topics::kClock, runtime::QosPreset::kClock);
  testing::Injector<DroneState> truth(tp, runtime::topics::kGroundTruth, runtime::QosPreset::kState);
  testing::Probe<ComponentStatus> status(tp, runtime::topics::kStatus, runtime::QosPreset::kStatus);
  ASSERT_TRUE(testing::wait_until([&] { return clock.matched() >= kDrones + 1 && truth.matched() >= 1; }, 20s));

  // In line4's lane, 2 m apart across it and 1.5 m apart along it, yawed
  // 0.6 rad so that each drone but the last has the next one 2.5 m away in
  // view; moving at 1 m/s.
  auto publish = [&](double t) {
    rosgraph_msgs::msg::Clock c;
    c.clock(runtime::to_msg_time(t));
    clock.publish(c);
    for (int i = 0; i < kDrones; ++i) {
      const double yaw = 0.6;
      DroneState s;
      s.header().stamp(runtime::to_msg_time(t));
      s.header().frame_id("world");
      s.drone_id(static_cast<uint32_t>(i));
      s.pose().position().x(10.0 + 1.5 * i + (t - 100.0));
      s.pose().position().y(-3.0 + 2.0 * i);
      s.pose().position().z(1.5);
      s.pose().orientation().w(std::cos(0.5 * yaw));
      s.pose().orientation().z(std::sin(0.5 * yaw));
      s.velocity().x(1.0);
      truth.publish(s);
    }
  };
  // 1 s to warm up, then 10 s of sim time at 100 Hz, advanced in real time
  // (each step waits for its wall-clock instant: pacing, not synchronisation).
  const double dt = 0.01;
  double t = 100.0;
  auto run = [&](double seconds) {
    const auto start = std::chrono::steady_clock::now();
    const double t0 = t;
    while (t < t0 + seconds) {
      t += dt;
      publish(t);
      const auto due = start + std::chrono::duration<double>(t - t0);
      testing::wait_until([&] { return std::chrono::steady_clock::now() >= due; }, 50ms, 1ms);
    }
  };
  // Frames are counted by their camera_info (one per frame, same stamp,
  // small): the images themselves would load this process.
  std::vector<std::unique_ptr<testing::Probe<sensor_msgs::msg::CameraInfo>>> infos;
  for (int i = 0; i < kDrones; ++i)
    infos.push_back(std::make_unique<testing::Probe<sensor_msgs::msg::CameraInfo>>(
        tp, "/drone_" + std::to_string(i) + "/camera/depth/camera_info", runtime::QosPreset::kSensor));
  run(1.0);
  const double t0 = t;
  run(10.0);
  const double t1 = t;
  run(1.0);  // the status of the window arrives (the status timer runs on sim time too)
  const auto st = status.samples();
  for (int i = 0; i < kDrones; ++i) {
    const std::string name = "camera_sim_" + std::to_string(i);
    int64_t frames = 0;
    for (const auto& c : infos[i]->samples()) {
      const double s = runtime::from_msg_time(c.header().stamp());
      if (s > t0 && s <= t1) ++frames;
    }
    std::printf("camera %d: %lld frames in 10 s of sim time (15 Hz = 150), render mean %.2f ms max %.2f ms, "
                "frame mean %.2f ms max %.2f ms; detector %d: %lld frames processed\n",
                i, static_cast<long long>(frames), 1e-3 * counter(st, kSimId, name, "render_us_mean"),
                1e-3 * counter(st, kSimId, name, "render_us_max"), 1e-3 * counter(st, kSimId, name, "frame_us_mean"),
                1e-3 * counter(st, kSimId, name, "frame_us_max"), i,
                static_cast<long long>(counter(st, static_cast<uint32_t>(i), "drone_detector", "frames_processed")));
    for (auto it = st.rbegin(); it != st.rend(); ++it)
      if (it->drone_id() == static_cast<uint32_t>(i) && it->component_name() == "drone_detector") {
        std::string c;
        for (size_t k = 0; k < it->counter_names().size(); ++k)
          c += it->counter_names()[k] + "=" + std::to_string(it->counter_values()[k]) + " ";
        std::printf("  detector %d (transport %s): %s\n", i, GetParam(), c.c_str());
        break;
      }
    EXPECT_GE(frames, 135) << name << " fell behind 15 Hz (or camera_info was lost)";
    EXPECT_LE(frames, 151) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(Transports, CameraSimLoad, ::testing::Values("udp", "udp+shm"),
                         [](const auto& info) { return std::string(info.index == 0 ? "Udp" : "UdpShm"); });

}  // namespace
}  // namespace swarmsight
