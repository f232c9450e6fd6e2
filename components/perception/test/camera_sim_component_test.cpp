// camera_sim in a real simulator container (sim time) feeding drone_detector
// in a real drone container: the test plays the world simulator (/clock and
// /sim/ground_truth for two drones at a known relative position) and checks
// the images camera_sim publishes and the detections that come out of the
// other process. Images are best effort, so every wait keeps the simulation
// running (clock + truth each step) until the outcome or a deadline.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <Eigen/Geometry>

#include "component_status.hpp"
#include "container_test.hpp"
#include "swarmsight/perception/scenario_scene.hpp"

namespace swarmsight {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;
using testing::describe_status;
using testing::status_counter;
using sensor_msgs::msg::Image;
using swarmsight_msgs::msg::ComponentStatus;
using swarmsight_msgs::msg::DetectionArray;
using swarmsight_msgs::msg::DroneState;

constexpr uint32_t kSimId = 100;  // the simulator container's own drone id
const std::string kLine4 = std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/line4.yaml";

class CameraSimComponent : public testing::ContainerTest {
 protected:
  struct Pose {
    Eigen::Vector3d p_WB;
    double yaw;
  };

  void start_sim(const std::string& extra_params = "") {
    start_drone(kSimId, write_config("sim.yaml", "container: {use_sim_time: true, status_period_s: 0.2}\n"
                                                 "components:\n  - component: camera_sim\n"
                                                 "    dedicated_thread: true\n"
                                                 "    params: {drone: 1, scenario: " + kLine4 + extra_params + "}\n"));
  }
  void start_detector() {
    start_drone(1, write_config("drone_1.yaml", "container: {use_sim_time: true, status_period_s: 0.2}\n"
                                                "components:\n  - component: drone_detector\n"
                                                "    dedicated_thread: true\n"));
  }

  static DroneState state(uint32_t id, double t, const Pose& p, const std::string& frame = "world") {
    DroneState s;
    s.header().stamp(runtime::to_msg_time(t));
    s.header().frame_id(frame);
    s.drone_id(id);
    s.pose().position().x(p.p_WB.x());
    s.pose().position().y(p.p_WB.y());
    s.pose().position().z(p.p_WB.z());
    s.pose().orientation().w(std::cos(0.5 * p.yaw));
    s.pose().orientation().z(std::sin(0.5 * p.yaw));
    s.yaw(p.yaw);
    return s;
  }

  struct Wires {
    testing::TestParticipant tp;
    testing::Injector<rosgraph_msgs::msg::Clock> clock{tp, runtime::topics::kClock, runtime::QosPreset::kClock};
    testing::Injector<DroneState> truth{tp, runtime::topics::kGroundTruth, runtime::QosPreset::kState};
    testing::Probe<DetectionArray> detections{tp, runtime::topics::kDetections, runtime::QosPreset::kEvent};
    testing::Probe<ComponentStatus> status{tp, runtime::topics::kStatus, runtime::QosPreset::kStatus};
  };

  /// One simulation step of 1/30 s: /clock, then the truth of `drones` at that time.
  void step(Wires& w, const std::vector<std::pair<uint32_t, Pose>>& drones) {
    t_ += 1.0 / 30.0;
    rosgraph_msgs::msg::Clock c;
    c.clock(runtime::to_msg_time(t_));
    w.clock.publish(c);
    for (const auto& [id, p] : drones) w.truth.publish(state(id, t_, p));
    sent_.push_back(t_);
  }
  /// Steps (each given 30 ms to take effect) until done() or the deadline.
  bool run_until(Wires& w, const std::vector<std::pair<uint32_t, Pose>>& drones, const std::function<bool()>& done,
                 std::chrono::seconds deadline = 20s) {
    const auto end = std::chrono::steady_clock::now() + deadline;
    while (std::chrono::steady_clock::now() < end) {
      step(w, drones);
      if (testing::wait_until(done, 30ms)) return true;
    }
    return false;
  }
  bool is_sent_stamp(double t) const {
    return std::any_of(sent_.begin(), sent_.end(), [&](double s) { return std::abs(s - t) < 1e-6; });
  }

  double t_ = 500.0;
  std::vector<double> sent_;
};

TEST_F(CameraSimComponent, TruthOfTwoDronesInDetectionOfTheOtherAtItsTrueRelativePositionOut) {
  start_sim();
  start_detector();
  Wires w;
  testing::Probe<Image> depth(w.tp, "/drone_1/camera/depth/image_raw", runtime::QosPreset::kSensor);
  ASSERT_TRUE(testing::wait_until([&] { return w.truth.matched() > 0 && w.clock.matched() >= 2; }, 15s))
      << log_of(kSimId) << log_of(1);

  // Drone 1 in the flight lane of line4 (no trunk within 4.5 m of y = 0),
  // yawed 0.3 rad; drone 2 at p_BT_B = (2.0, 0.4, 0.1) in drone 1's body frame.
  const Pose observer{{10.0, 0.0, 1.5}, 0.3};
  const Eigen::Vector3d p_BT_B(2.0, 0.4, 0.1);
  const Eigen::Matrix3d R_WB = Eigen::AngleAxisd(observer.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Pose target{observer.p_WB + R_WB * p_BT_B, -0.5};
  auto ours = [&] {
    std::vector<DetectionArray> v;
    for (const auto& a : w.detections.samples())
      if (a.observer_id() == 1) v.push_back(a);
    return v;
  };
  ASSERT_TRUE(run_until(w, {{1, observer}, {2, target}}, [&] { return ours().size() >= 3; }))
      << describe_status(w.status.samples(), "camera_sim") << "\n"
      << describe_status(w.status.samples(), "drone_detector") << "\n"
      << log_of(kSimId) << log_of(1);

  const double tol = 0.05 + 0.02 * p_BT_B.norm();
  for (const auto& a : ours()) {
    EXPECT_TRUE(is_sent_stamp(runtime::from_msg_time(a.header().stamp())))
        << "detection stamp " << runtime::from_msg_time(a.header().stamp()) << " is not a truth time";
    ASSERT_EQ(a.detections().size(), 1u);
    const auto& d = a.detections()[0];
    const Eigen::Vector3d p(d.position_body().x(), d.position_body().y(), d.position_body().z());
    EXPECT_LT((p - p_BT_B).norm(), tol) << "detected " << p.transpose() << ", true " << p_BT_B.transpose();
  }
  // The images themselves: the drone's camera frame, the encoding asked for,
  // stamped with a truth time.
  ASSERT_FALSE(depth.samples().empty());
  const Image img = depth.samples().back();
  EXPECT_EQ(img.header().frame_id(), "drone_1/camera");
  EXPECT_EQ(img.encoding(), "16UC1");
  EXPECT_EQ(img.width(), 640u);
  EXPECT_EQ(img.height(), 480u);
  EXPECT_EQ(img.step(), 1280u);
  EXPECT_TRUE(is_sent_stamp(runtime::from_msg_time(img.header().stamp())));
  // Render time is measured and reported (the status timer runs on sim time: keep the clock going).
  ASSERT_TRUE(run_until(w, {{1, observer}, {2, target}},
                        [&] { return status_counter(w.status.samples(), "camera_sim", "frames_published") >= 3; }, 5s))
      << describe_status(w.status.samples(), "camera_sim");
  EXPECT_GT(status_counter(w.status.samples(), "camera_sim", "render_us_mean"), 0)
      << describe_status(w.status.samples(), "camera_sim");
}

TEST_F(CameraSimComponent, RendersTheScenariosForestAtTheTrunkItFaces) {
  start_sim(", encoding: 32FC1");
  Wires w;
  testing::Probe<Image> depth(w.tp, "/drone_1/camera/depth/image_raw", runtime::QosPreset::kSensor);
  ASSERT_TRUE(testing::wait_until([&] { return w.truth.matched() > 0; }, 15s)) << log_of(kSimId);

  // A trunk of the scenario's forest (the world simulator's generator), and
  // drone 1 2 m in front of its surface, facing it.
  const auto world = perception::load_scenario_world(kLine4);
  const perception::TreeCylinder* tree = nullptr;
  for (const auto& t : world.trees)
    if (t.x > 10.0 && t.x < 90.0 && std::abs(t.y) > 6.0) {
      tree = &t;
      break;
    }
  ASSERT_NE(tree, nullptr);
  const double side = tree->y > 0 ? -1.0 : 1.0;  // stand on the lane side of it
  const Pose observer{{tree->x, tree->y + side * (tree->radius + 2.0), 1.5}, side > 0 ? -M_PI / 2 : M_PI / 2};
  ASSERT_TRUE(run_until(w, {{1, observer}}, [&] { return depth.samples().size() >= 2; })) << log_of(kSimId);

  const Image img = depth.samples().back();
  ASSERT_EQ(img.encoding(), "32FC1");
  ASSERT_EQ(img.data().size(), 640u * 480u * 4u);
  // Median depth of a 5x5 patch at the principal point: the trunk's surface,
  // 2 m from the body centre = 1.92 m from the camera (mounted 8 cm ahead).
  std::vector<float> patch;
  for (int v = 241; v <= 245; ++v)
    for (int u = 319; u <= 323; ++u) {
      float z;
      std::memcpy(&z, img.data().data() + (static_cast<size_t>(v) * 640 + u) * 4, 4);
      patch.push_back(z);
    }
  std::nth_element(patch.begin(), patch.begin() + 12, patch.end());
  EXPECT_NEAR(patch[12], 1.92, 0.1) << "tree at (" << tree->x << ", " << tree->y << ") r " << tree->radius;
}

TEST_F(CameraSimComponent, BadAndStaleTruthIsDroppedByReasonAndRendersNothing) {
  start_sim();
  Wires w;
  testing::Probe<Image> depth(w.tp, "/drone_1/camera/depth/image_raw", runtime::QosPreset::kSensor);
  ASSERT_TRUE(testing::wait_until([&] { return w.truth.matched() > 0; }, 15s)) << log_of(kSimId);
  const Pose p{{10.0, 0.0, 1.5}, 0.0};
  Pose nan = p;
  nan.p_WB.x() = std::numeric_limits<double>::quiet_NaN();
  auto bad_step = [&] {
    t_ += 1.0 / 30.0;
    rosgraph_msgs::msg::Clock c;
    c.clock(runtime::to_msg_time(t_));
    w.clock.publish(c);
    w.truth.publish(state(1, t_, nan));          // nan_truth
    w.truth.publish(state(7, t_, p));            // unknown_drone: line4 has drones 0-3
    w.truth.publish(state(2, t_, p, "map"));     // wrong_frame
  };
  auto dropped = [&](const char* reason) {
    return status_counter(w.status.samples(), "camera_sim", std::string("drop.") + reason);
  };
  const auto end = std::chrono::steady_clock::now() + 20s;
  bool all = false;
  while (!all && std::chrono::steady_clock::now() < end) {
    bad_step();
    all = testing::wait_until(
        [&] { return dropped("nan_truth") >= 1 && dropped("unknown_drone") >= 1 && dropped("wrong_frame") >= 1 &&
                     dropped("no_truth") >= 1; },
        30ms);
  }
  ASSERT_TRUE(all) << describe_status(w.status.samples(), "camera_sim");
  EXPECT_TRUE(depth.samples().empty()) << "no valid truth of drone 1: no frame";

  // Good truth renders; then the clock runs on without truth: stale, no more frames.
  ASSERT_TRUE(run_until(w, {{1, p}}, [&] { return !depth.samples().empty(); })) << log_of(kSimId);
  const double last_truth = t_;
  const auto stale_end = std::chrono::steady_clock::now() + 20s;
  bool stale = false;
  while (!stale && std::chrono::steady_clock::now() < stale_end) {
    t_ += 1.0 / 30.0;
    rosgraph_msgs::msg::Clock c;
    c.clock(runtime::to_msg_time(t_));
    w.clock.publish(c);
    stale = testing::wait_until([&] { return dropped("stale_truth") >= 2; }, 30ms);
  }
  ASSERT_TRUE(stale) << describe_status(w.status.samples(), "camera_sim");
  for (const auto& img : depth.samples())
    EXPECT_LE(runtime::from_msg_time(img.header().stamp()), last_truth + 1e-6) << "a frame from stale truth";
  group_.stop_all(3s);
  EXPECT_THAT(log_of(kSimId), HasSubstr("dropped input (nan_truth"));
}

TEST_F(CameraSimComponent, MissingScenarioIsALoadErrorNamingTheFile) {
  const std::string missing = dir_ + "/no_such_scenario.yaml";
  const size_t c = start_drone(kSimId, write_config("sim.yaml", "components:\n  - component: camera_sim\n"
                                                                "    params: {drone: 1, scenario: " + missing + "}\n"));
  ASSERT_TRUE(group_.wait_all(15s)) << log_of(kSimId);
  EXPECT_EQ(group_.children()[c].exit_code, 2) << log_of(kSimId);
  EXPECT_EQ(group_.children()[c].term_signal, 0);
  EXPECT_THAT(log_of(kSimId), HasSubstr(missing));
}

}  // namespace
}  // namespace swarmsight
