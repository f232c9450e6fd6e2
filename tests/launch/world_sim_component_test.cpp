// The world_sim DDS component in a real sim container, with the test's own
// participant standing in for the drones: what it publishes (clock, VIO,
// ground truth, detections), that a correction on ~/odometry moves what the
// drone flies on, and that it gives up with an error when no drone comes up.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "container_test.hpp"

namespace swarmsight {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using runtime::QosPreset;

class WorldSimComponent : public testing::ContainerTest {
 protected:
  // fidelity ideal (true ids, a frame per observer at every camera tick) unless a test asks for realistic.
  std::string sim_config(const std::string& mode, double start_timeout_s, bool wait_for_swarm = false,
                         const std::string& fidelity = "ideal") {
    result_ = dir_ + "/result.json";
    // clang-format off
    return write_config("sim.yaml",
                        "container: {use_sim_time: false, leader: \"off\", can_lead: false, status_period_s: 0, "
                        "role: sim}\n"
                        "dds: {transport: udp, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n"
                        "components:\n"
                        "  - component: world_sim\n"
                        "    params: {scenario: " + testing::source_dir() + "/config/scenarios/test_pair_short.yaml, "
                        "mode: " + mode + ", speed: 4, progress_period_s: 1, drain_s: 0.2, start_timeout_s: " +
                        std::to_string(start_timeout_s) + ", wait_for_swarm: " +
                        (wait_for_swarm ? "true" : "false") + ", fidelity: " + fidelity + ", result: " + result_ + "}\n");
    // clang-format on
  }
  nlohmann::json result() { return nlohmann::json::parse(testing::read_file(result_)); }
  std::string result_;
};

TEST_F(WorldSimComponent, GivesUpWithAnErrorWhenNoDroneComesUp) {
  start_drone(0, sim_config("passive", 1.0));
  ASSERT_TRUE(testing::wait_until([&] { return fs::exists(result_); }, 20s)) << log_of(0);
  const auto r = result();
  ASSERT_TRUE(r.contains("error")) << r.dump();
  EXPECT_NE(r["error"].get<std::string>().find("no VIO reader of drone 0"), std::string::npos) << r.dump();
}

TEST_F(WorldSimComponent, PublishesTheWorldAndFliesOnTheCorrection) {
  testing::TestParticipant tp;
  using Odom = nav_msgs::msg::Odometry;
  testing::Probe<Odom> vio0(tp, "/drone_0/vio/odometry", QosPreset::kSensor);
  testing::Probe<Odom> vio1(tp, "/drone_1/vio/odometry", QosPreset::kSensor);
  testing::Probe<rosgraph_msgs::msg::Clock> clock(tp, runtime::topics::kClock, QosPreset::kClock);
  testing::Probe<swarmsight_msgs::msg::DroneState> truth(tp, runtime::topics::kGroundTruth, QosPreset::kState);
  // The simulator starts when the detections have one reader per drone: two probes stand in for two drones.
  testing::Probe<swarmsight_msgs::msg::DetectionArray> det_a(tp, runtime::topics::kDetections, QosPreset::kEvent);
  testing::Probe<swarmsight_msgs::msg::DetectionArray> det_b(tp, runtime::topics::kDetections, QosPreset::kEvent);
  testing::Injector<Odom> corrected0(tp, "/drone_0/odometry", QosPreset::kSensor);
  start_drone(0, sim_config("passive", 30.0));

  // Drone 0's "corrector": its VIO back with p̂ = p_vio − d, d = 0.5 m along y.
  const double d_y = 0.5;
  size_t relayed = 0;
  ASSERT_TRUE(testing::wait_until(
      [&] {
        const auto v = vio0.samples();
        while (relayed < v.size()) {
          Odom m = v[relayed++];
          m.pose().pose().position().y(m.pose().pose().position().y() - d_y);
          corrected0.publish(m);
        }
        return fs::exists(result_);
      },
      40s, 5ms))
      << log_of(0);

  const auto r = result();
  ASSERT_FALSE(r.contains("error")) << r.dump();
  EXPECT_EQ(r["mode"], "passive");
  EXPECT_EQ(r["summary"]["samples"], 31);  // 3 s at 10 Hz, both ends
  EXPECT_GT(r["extra"]["world_sim"]["corrections"].get<int>(), 100);
  // The controller flew drone 0 on VIO − d: its estimate is d off its truth (VIO drift over 3 m is cm).
  const auto& track0 = r["tracks"][0];
  const double err_y = track0["p_true"].back()[1].get<double>() - track0["p_est"].back()[1].get<double>();
  EXPECT_NEAR(err_y, d_y, 0.15);
  const auto& track1 = r["tracks"][1];
  EXPECT_NEAR(track1["p_true"].back()[1].get<double>() - track1["p_est"].back()[1].get<double>(), 0.0, 0.15);

  // Sim time: /clock increasing to the end of the flight and beyond (drain).
  const auto c = clock.samples();
  ASSERT_FALSE(c.empty());
  for (size_t i = 1; i < c.size(); ++i)
    ASSERT_GE(runtime::from_msg_time(c[i].clock()), runtime::from_msg_time(c[i - 1].clock()));
  EXPECT_GE(runtime::from_msg_time(c.back().clock()), 3.0);
  // VIO at 200 Hz of sim time, frame drone_<i>/odom (best effort on loopback: most of 600 samples arrive).
  for (auto* p : {&vio0, &vio1}) {
    const auto v = p->samples();
    EXPECT_GT(v.size(), 400u);
    for (size_t i = 1; i < v.size(); ++i)
      EXPECT_GT(runtime::from_msg_time(v[i].header().stamp()), runtime::from_msg_time(v[i - 1].header().stamp()));
  }
  EXPECT_EQ(vio1.samples().front().header().frame_id(), "drone_1/odom");
  // Ground truth in "world" for both drones at >= 30 Hz.
  std::set<uint32_t> ids;
  size_t n0 = 0;
  for (const auto& s : truth.samples()) {
    EXPECT_EQ(s.header().frame_id(), "world");
    ids.insert(s.drone_id());
    n0 += s.drone_id() == 0;
  }
  EXPECT_EQ(ids, (std::set<uint32_t>{0, 1}));
  EXPECT_GE(n0, 60u);
  // Detections: one array per observer per frame (15 Hz), stamped at a VIO tick of the flight.
  const auto dets = det_a.samples();
  EXPECT_GT(dets.size(), 60u);
  for (const auto& a : dets) {
    EXPECT_LT(a.observer_id(), 2u);
    const double t = runtime::from_msg_time(a.header().stamp());
    EXPECT_NEAR(t * 200.0, std::round(t * 200.0), 1e-3);
    for (const auto& d : a.detections()) EXPECT_EQ(d.target_id(), 1 - static_cast<int>(a.observer_id()));
  }
}

// Realistic fidelity on the wire: anonymous detections (target_id -1, what the
// leader's drift_estimator associates), stamped at image times, with the
// detector's range-dependent covariance (not sigma² I). omni: the pair abreast sees each other.
TEST_F(WorldSimComponent, RealisticDetectionsAreAnonymousOnTheWire) {
  testing::TestParticipant tp;
  using Odom = nav_msgs::msg::Odometry;
  testing::Probe<Odom> vio0(tp, "/drone_0/vio/odometry", QosPreset::kSensor);
  testing::Probe<Odom> vio1(tp, "/drone_1/vio/odometry", QosPreset::kSensor);
  testing::Probe<swarmsight_msgs::msg::DetectionArray> det_a(tp, runtime::topics::kDetections, QosPreset::kEvent);
  testing::Probe<swarmsight_msgs::msg::DetectionArray> det_b(tp, runtime::topics::kDetections, QosPreset::kEvent);
  start_drone(0, sim_config("omni", 30.0, false, "realistic"));
  ASSERT_TRUE(testing::wait_until([&] { return fs::exists(result_); }, 40s)) << log_of(0);
  const auto r = result();
  ASSERT_FALSE(r.contains("error")) << r.dump();
  EXPECT_EQ(r["extra"]["fidelity"], "realistic");
  const auto dets = det_a.samples();
  ASSERT_GT(dets.size(), 40u) << "omni at 2 m: most frames of both drones see the other";
  size_t n = 0, anisotropic = 0;
  for (const auto& a : dets) {
    const double t = runtime::from_msg_time(a.header().stamp());
    EXPECT_NEAR(t * 200.0, std::round(t * 200.0), 1e-3) << "stamped at an image (VIO tick) time";
    for (const auto& d : a.detections()) {
      EXPECT_EQ(d.target_id(), -1) << "anonymous";
      const auto& c = d.covariance();
      EXPECT_NEAR(c[1], c[3], 1e-12) << "symmetric";
      anisotropic += std::abs(c[0] - c[4]) > 1e-6 || std::abs(c[0] - c[8]) > 1e-6;
      ++n;
    }
  }
  EXPECT_GT(n, 40u);
  EXPECT_GT(anisotropic, n / 2) << "depth and lateral stds differ: the detector's nominal covariance";
  // Reliable, keep-last 50: a reader stalled by a loaded host may lose a few to overwriting.
  const auto published = r["extra"]["world_sim"]["detections_published"].get<size_t>();
  EXPECT_LE(n, published);
  EXPECT_GE(10 * n, 9 * published) << "the simulator's detections reached the reader";
}

swarmsight_msgs::msg::ComponentStatus status_of(uint32_t drone, const std::string& component, bool active,
                                                const std::vector<std::pair<std::string, uint64_t>>& counters) {
  swarmsight_msgs::msg::ComponentStatus s;
  s.drone_id(drone);
  s.component_name(component);
  s.active(active);
  for (const auto& [k, v] : counters) {
    s.counter_names().push_back(k);
    s.counter_values().push_back(v);
  }
  return s;
}

// The start gate: with wait_for_swarm the clock runs and the drones hover at
// their start poses until /swarm/status shows an operational swarm (here the
// test plays two drones' leader_election, drift_estimator and
// localization_corrector); only then does the flight, and with it the
// detections, begin.
TEST_F(WorldSimComponent, HoversUntilTheSwarmIsOperationalThenFlies) {
  testing::TestParticipant tp;
  using Odom = nav_msgs::msg::Odometry;
  using swarmsight_msgs::msg::ComponentStatus;
  testing::Probe<Odom> vio0(tp, "/drone_0/vio/odometry", QosPreset::kSensor);
  testing::Probe<Odom> vio1(tp, "/drone_1/vio/odometry", QosPreset::kSensor);
  testing::Probe<rosgraph_msgs::msg::Clock> clock(tp, runtime::topics::kClock, QosPreset::kClock);
  testing::Probe<swarmsight_msgs::msg::DetectionArray> det_a(tp, runtime::topics::kDetections, QosPreset::kEvent);
  testing::Probe<swarmsight_msgs::msg::DetectionArray> det_b(tp, runtime::topics::kDetections, QosPreset::kEvent);
  testing::Injector<ComponentStatus> status(tp, runtime::topics::kStatus, QosPreset::kStatus);
  start_drone(0, sim_config("passive", 30.0, true));

  const std::string states = std::string("matched_writers:") + runtime::topics::kStates;
  const std::string dets = std::string("matched_writers:") + runtime::topics::kDetections;
  const std::string drift = std::string("matched_readers:") + runtime::topics::kDrift;
  auto publish_swarm = [&](bool drone1_has_leader) {
    for (uint32_t i = 0; i < 2; ++i) {
      const bool has = i == 0 || drone1_has_leader;
      status.publish(status_of(i, "leader_election", true,
                               {{"term", has ? 1 : 0}, {"has_leader", has}, {"leader_id", 0}, {"is_leader", i == 0}}));
      status.publish(status_of(i, "drift_estimator", i == 0,
                               {{"filter_drones", i == 0 ? 2 : 0}, {states, 2}, {dets, 1}, {drift, 2}}));
      status.publish(status_of(i, "localization_corrector", true, {{"drifts_accepted", 5}}));
    }
  };

  // Pre-flight: the clock runs, VIO reports the start pose, nothing else flies.
  auto clock_s = [&] {
    const auto c = clock.samples();
    return c.empty() ? 0.0 : runtime::from_msg_time(c.back().clock());
  };
  ASSERT_TRUE(testing::wait_until([&] {
    publish_swarm(false);
    return clock_s() > 2.0 && vio0.samples().size() > 50;
  }, 20s, 20ms)) << log_of(0);
  EXPECT_FALSE(fs::exists(result_));
  EXPECT_TRUE(det_a.samples().empty());
  {
    const auto v = vio0.samples();
    for (const auto& m : v) {
      EXPECT_DOUBLE_EQ(m.pose().pose().position().x(), v.front().pose().pose().position().x());
      EXPECT_DOUBLE_EQ(m.pose().pose().position().y(), v.front().pose().pose().position().y());
      EXPECT_DOUBLE_EQ(m.twist().twist().linear().x(), 0.0);
    }
  }
  // What it waits for is said (after 2 s, then every 5 s; an early line may
  // still name a reader that has not matched yet on a loaded machine).
  EXPECT_TRUE(testing::wait_until([&] {
    publish_swarm(false);
    return log_of(0).find("drone_1 has no leader") != std::string::npos;
  }, 15s, 20ms)) << log_of(0);
  EXPECT_FALSE(fs::exists(result_));

  // The swarm comes up: the flight starts and ends normally.
  ASSERT_TRUE(testing::wait_until([&] {
    publish_swarm(true);
    return fs::exists(result_);
  }, 30s, 20ms)) << log_of(0);
  const auto r = result();
  ASSERT_FALSE(r.contains("error")) << r.dump();
  const double t0 = r["extra"]["world_sim"]["preflight_clock_s"].get<double>();
  EXPECT_GT(t0, 2.0);
  EXPECT_EQ(r["summary"]["samples"], 31);  // the full 3 s flight, measured from the flight's start
  // Stamps are clock times: detections only from the flight, VIO increasing across the start.
  const auto d = det_a.samples();
  ASSERT_GT(d.size(), 60u);
  // (Stamps travel with ns resolution: t0 itself may come back 1e-15 s lower.)
  EXPECT_GE(runtime::from_msg_time(d.front().header().stamp()), t0 - 1e-6);
  const auto v = vio1.samples();
  for (size_t i = 1; i < v.size(); ++i)
    ASSERT_GT(runtime::from_msg_time(v[i].header().stamp()), runtime::from_msg_time(v[i - 1].header().stamp()));
  EXPECT_GE(runtime::from_msg_time(v.back().header().stamp()), t0 + 2.9);
}

}  // namespace
}  // namespace swarmsight
