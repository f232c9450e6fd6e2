// local_mapper's depth path in a real `swarmsight container` (drone 1, with
// drone_detector beside it): the test renders depth + gray images of a trunk
// and another drone with the camera simulator and publishes them with
// camera_info and VIO odometry; the detector's own detections mask the drone.
// The observable result is the map itself: the component writes it as an
// OctoMap .bt at shutdown (save_map_path) and the test reads it back.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include "component_status.hpp"
#include "container_test.hpp"
#include "swarmsight/perception/camera_renderer.hpp"

namespace swarmsight {
namespace {

using namespace std::chrono_literals;
using testing::describe_status;
using testing::status_counter;
using sensor_msgs::msg::CameraInfo;
using sensor_msgs::msg::Image;
using swarmsight_msgs::msg::ComponentStatus;

Image to_image(const cv::Mat& m, const std::string& encoding, double t) {
  Image img;
  img.header().stamp(runtime::to_msg_time(t));
  img.header().frame_id("drone_1/camera");
  img.width(static_cast<uint32_t>(m.cols));
  img.height(static_cast<uint32_t>(m.rows));
  img.encoding(encoding);
  img.step(static_cast<uint32_t>(m.step[0]));
  img.data().assign(m.datastart, m.dataend);
  return img;
}

class LocalMapperDepth : public testing::ContainerTest {
 protected:
  void SetUp() override {
    ContainerTest::SetUp();
    // Drone 1 hovering at 1.5 m facing +x; a trunk 3 m ahead to the right,
    // drone 2 2 m ahead to the left (as in depth_insert_test).
    scene_.trees.push_back({3.0, -0.6, 0.2, 0.0, 6.0});
    scene_.drones.push_back({1, p_WB_, Eigen::Matrix3d::Identity(), {0.15, 0.15, 0.05}});
    scene_.drones.push_back({2, p_WD_, Eigen::Matrix3d::Identity(), {0.15, 0.15, 0.05}});
    map_path_ = dir_ + "/map.bt";
  }

  void start(const std::string& mapper_params, bool with_detector) {
    std::string cfg = "container: {status_period_s: 0.2}\ncomponents:\n";
    if (with_detector) cfg += "  - component: drone_detector\n    dedicated_thread: true\n";
    cfg += "  - component: local_mapper\n    params: {input: depth, save_map_path: " + map_path_ + mapper_params + "}\n";
    start_drone(1, write_config("drone_1.yaml", cfg));
  }

  struct Wires {
    testing::TestParticipant tp;
    testing::Injector<Image> depth{tp, "/drone_1/camera/depth/image_raw", runtime::QosPreset::kSensor};
    testing::Injector<Image> gray{tp, "/drone_1/camera/gray/image_raw", runtime::QosPreset::kSensor};
    testing::Injector<CameraInfo> info{tp, "/drone_1/camera/depth/camera_info", runtime::QosPreset::kSensor};
    testing::Injector<nav_msgs::msg::Odometry> odom{tp, "/drone_1/vio/odometry", runtime::QosPreset::kSensor};
    testing::Probe<ComponentStatus> status{tp, runtime::topics::kStatus, runtime::QosPreset::kStatus};
  };

  void send_frame(Wires& w) {
    t_ += 1.0 / 15.0;
    nav_msgs::msg::Odometry o;
    o.header().frame_id("drone_1/odom");
    o.pose().pose().position().x(p_WB_.x());
    o.pose().pose().position().y(p_WB_.y());
    o.pose().pose().position().z(p_WB_.z());
    o.pose().pose().orientation().w(1.0);
    for (double dt : {-0.005, 0.0, 0.005}) {
      o.header().stamp(runtime::to_msg_time(t_ + dt));
      w.odom.publish(o);
    }
    renderer_.render(scene_, 1, p_WB_, Eigen::Matrix3d::Identity(), frame_);
    const auto& K = renderer_.intrinsics();
    CameraInfo c;
    c.header().stamp(runtime::to_msg_time(t_));
    c.width(static_cast<uint32_t>(K.width));
    c.height(static_cast<uint32_t>(K.height));
    c.k({K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0});
    w.info.publish(c);
    w.depth.publish(to_image(frame_.depth_m, "32FC1", t_));
    w.gray.publish(to_image(frame_.gray, "mono8", t_));
  }

  bool send_until(Wires& w, const std::function<bool()>& done, int max_frames = 100) {
    for (int i = 0; i < max_frames; ++i) {
      send_frame(w);
      if (testing::wait_until(done, 150ms)) return true;
    }
    return false;
  }

  /// The saved map (stops the container first: it is written at shutdown).
  std::unique_ptr<octomap::OcTree> saved_map() {
    group_.stop_all(5s);
    auto tree = std::make_unique<octomap::OcTree>(0.1);
    if (!tree->readBinary(map_path_)) return nullptr;
    return tree;
  }
  static bool occupied_near(const octomap::OcTree& t, const Eigen::Vector3d& p, double r) {
    const double s = t.getResolution();
    for (double dx = -r; dx <= r + 1e-9; dx += s)
      for (double dy = -r; dy <= r + 1e-9; dy += s)
        for (double dz = -r; dz <= r + 1e-9; dz += s) {
          const auto* n = t.search(p.x() + dx, p.y() + dy, p.z() + dz);
          if (n && t.isNodeOccupied(n)) return true;
        }
    return false;
  }
  static bool known_free(const octomap::OcTree& t, const Eigen::Vector3d& p) {
    const auto* n = t.search(p.x(), p.y(), p.z());
    return n && !t.isNodeOccupied(n);
  }

  perception::CameraSimParams sim_;
  perception::CameraRenderer renderer_{sim_, perception::CameraMount{}};
  perception::Scene scene_;
  perception::RenderedFrame frame_;
  Eigen::Vector3d p_WB_{0.0, 0.0, 1.5};
  Eigen::Vector3d p_WD_{2.0, 0.5, 1.5};
  std::string map_path_;
  double t_ = 200.0;
};

TEST_F(LocalMapperDepth, DetectedDroneIsMaskedOutOfTheMapAndTheTrunkIsMapped) {
  // One frame inserted before its detections arrive maps the drone. A depth
  // image whose gray image was lost reaches the detector's output only after
  // its pairing timeout, and this test runs on a shared, loaded machine: a
  // generous wait keeps it deterministic (late ones would be counted below).
  start(", detection_wait_s: 1.5", /*with_detector=*/true);
  Wires w;
  ASSERT_TRUE(testing::wait_until(
      [&] { return w.depth.matched() >= 2 && w.odom.matched() >= 1 && w.info.matched() >= 2; }, 15s))
      << log_of(1);
  ASSERT_TRUE(
      send_until(w, [&] { return status_counter(w.status.samples(), "local_mapper", "depth_frames_masked") >= 3; }))
      << describe_status(w.status.samples(), "local_mapper") << "\n"
      << describe_status(w.status.samples(), "drone_detector") << "\n"
      << log_of(1);
  EXPECT_GT(status_counter(w.status.samples(), "local_mapper", "depth_pixels_masked"), 0);
  EXPECT_EQ(status_counter(w.status.samples(), "local_mapper", "drop.late_detections"), -1);
  const std::string counters = describe_status(w.status.samples(), "local_mapper") + "\n" +
                               describe_status(w.status.samples(), "drone_detector");
  auto map = saved_map();
  ASSERT_TRUE(map) << "no map at " << map_path_ << "\n" << log_of(1);
  EXPECT_FALSE(occupied_near(*map, p_WD_, 0.2)) << "the detected drone is in the map as an obstacle\n"
                                                << counters << "\n" << log_of(1);
  EXPECT_TRUE(occupied_near(*map, {2.8, -0.6, 1.5}, 0.2)) << "the trunk is missing";
  EXPECT_TRUE(known_free(*map, {1.5, -0.3, 1.5})) << "free space in front of the trunk is not known";
  EXPECT_THAT(log_of(1), ::testing::HasSubstr("map written to " + map_path_));
}

TEST_F(LocalMapperDepth, WithoutMaskingTheOtherDroneIsMappedAsAnObstacle) {
  start(", mask_drones: false", /*with_detector=*/false);
  Wires w;
  ASSERT_TRUE(testing::wait_until([&] { return w.depth.matched() >= 1 && w.odom.matched() >= 1; }, 15s)) << log_of(1);
  ASSERT_TRUE(
      send_until(w, [&] { return status_counter(w.status.samples(), "local_mapper", "depth_frames_inserted") >= 3; }))
      << describe_status(w.status.samples(), "local_mapper") << "\n"
      << log_of(1);
  EXPECT_EQ(status_counter(w.status.samples(), "local_mapper", "depth_pixels_masked"), 0);
  auto map = saved_map();
  ASSERT_TRUE(map) << log_of(1);
  EXPECT_TRUE(occupied_near(*map, p_WD_, 0.2));
  EXPECT_TRUE(occupied_near(*map, {2.8, -0.6, 1.5}, 0.2));
}

TEST_F(LocalMapperDepth, ImagesWithoutCameraInfoOrPoseAreDroppedByReason) {
  start(", mask_drones: false", /*with_detector=*/false);
  Wires w;
  ASSERT_TRUE(testing::wait_until([&] { return w.depth.matched() >= 1; }, 15s)) << log_of(1);
  renderer_.render(scene_, 1, p_WB_, Eigen::Matrix3d::Identity(), frame_);
  const auto dropped = [&](const char* r) {
    return status_counter(w.status.samples(), "local_mapper", std::string("drop.") + r);
  };
  // No camera_info yet.
  ASSERT_TRUE(testing::wait_until(
      [&] {
        w.depth.publish(to_image(frame_.depth_m, "32FC1", t_ += 0.1));
        return dropped("no_camera_info") >= 1;
      },
      15s))
      << describe_status(w.status.samples(), "local_mapper");
  // camera_info but no odometry: no pose at the image stamp.
  const auto& K = renderer_.intrinsics();
  CameraInfo c;
  c.width(static_cast<uint32_t>(K.width));
  c.height(static_cast<uint32_t>(K.height));
  c.k({K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0});
  ASSERT_TRUE(testing::wait_until(
      [&] {
        w.info.publish(c);
        w.depth.publish(to_image(frame_.depth_m, "32FC1", t_ += 0.1));
        return dropped("no_pose") >= 1;
      },
      15s))
      << describe_status(w.status.samples(), "local_mapper");
  EXPECT_EQ(status_counter(w.status.samples(), "local_mapper", "depth_frames_inserted"), 0);
}

}  // namespace
}  // namespace swarmsight
