// drone_detector in a real `swarmsight container` process (drone 3): this test
// renders depth + gray frames with the camera simulator, publishes them as
// sensor_msgs/Image + CameraInfo, and checks /swarm/detections and
// /swarm/status. Images are best effort, so every wait re-sends frames until
// the expected outcome or a deadline; no sleeps.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include <Eigen/Geometry>

#include "swarmsight/perception/camera_renderer.hpp"
#include "test_support.hpp"
#include "tiny_onnx.hpp"

namespace swarmsight {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;
using perception::CameraIntrinsics;
using sensor_msgs::msg::CameraInfo;
using sensor_msgs::msg::Image;
using swarmsight_msgs::msg::ComponentStatus;
using swarmsight_msgs::msg::DetectionArray;

constexpr uint32_t kObserver = 3;

sensor_msgs::msg::Image to_image(const cv::Mat& m, const std::string& encoding, double t) {
  Image img;
  img.header().stamp(runtime::to_msg_time(t));
  img.header().frame_id("drone_3/camera_optical");
  img.width(static_cast<uint32_t>(m.cols));
  img.height(static_cast<uint32_t>(m.rows));
  img.encoding(encoding);
  img.is_bigendian(0);
  img.step(static_cast<uint32_t>(m.step[0]));
  img.data().assign(m.datastart, m.dataend);
  return img;
}

CameraInfo to_camera_info(const CameraIntrinsics& K, double t) {
  CameraInfo c;
  c.header().stamp(runtime::to_msg_time(t));
  c.width(static_cast<uint32_t>(K.width));
  c.height(static_cast<uint32_t>(K.height));
  c.distortion_model("plumb_bob");
  c.d(std::vector<double>(5, 0.0));
  c.k({K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0});
  c.r({1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0});
  c.p({K.fx, 0.0, K.cx, 0.0, 0.0, K.fy, K.cy, 0.0, 0.0, 0.0, 1.0, 0.0});
  return c;
}

double tolerance(double range) { return 0.05 + 0.02 * range; }

/// Value of a counter in the newest status of drone 3's drone_detector (-1: not reported).
int64_t counter(const std::vector<ComponentStatus>& v, const std::string& name) {
  for (auto it = v.rbegin(); it != v.rend(); ++it) {
    if (it->drone_id() != kObserver || it->component_name() != "drone_detector") continue;
    for (size_t i = 0; i < it->counter_names().size(); ++i)
      if (it->counter_names()[i] == name) return static_cast<int64_t>(it->counter_values()[i]);
    return -1;
  }
  return -1;
}

/// The newest status of drone 3's drone_detector as "name=value ..." (for failure messages).
std::string describe(const std::vector<ComponentStatus>& v) {
  for (auto it = v.rbegin(); it != v.rend(); ++it) {
    if (it->drone_id() != kObserver || it->component_name() != "drone_detector") continue;
    std::string out;
    for (size_t i = 0; i < it->counter_names().size(); ++i)
      out += it->counter_names()[i] + "=" + std::to_string(it->counter_values()[i]) + " ";
    return out + "| " + it->summary();
  }
  return "no status";
}

class DroneDetectorComponent : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::unique_domain();
    dir_ = testing::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    // Observer 3 at 1.5 m over the ground, yawed 0.4 rad; drone 1 2 m ahead,
    // drone 2 about 1 m away to the left; one trunk off to the right, farther.
    R_WB_ = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    truth_B_ = {{2.0, 0.0, 0.0}, {0.9, 0.45, 0.05}};
    scene_.ground = true;
    scene_.drones.push_back(drone(kObserver, p_WB_));
    for (size_t i = 0; i < truth_B_.size(); ++i)
      scene_.drones.push_back(drone(static_cast<int>(i + 1), p_WB_ + R_WB_ * truth_B_[i]));
    const Eigen::Vector3d p_W_tree = p_WB_ + R_WB_ * Eigen::Vector3d(3.5, -1.3, 0.0);
    scene_.trees.push_back({p_W_tree.x(), p_W_tree.y(), 0.15, 0.0, 8.0});
  }
  void TearDown() override {
    group_.stop_all(3s);
    runtime::clean_stale_shm();
  }

  static perception::DroneShape drone(int id, const Eigen::Vector3d& p_WD) {
    return {id, p_WD, Eigen::AngleAxisd(0.3 * id, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {0.15, 0.15, 0.05}};
  }

  size_t start(const std::string& params) {
    const std::string cfg = dir_ + "/drone_3.yaml";
    std::ofstream(cfg) << "container:\n  status_period_s: 0.2\n"
                          "components:\n  - component: drone_detector\n    dedicated_thread: true\n"
                          "    params: " << params << "\n";
    return group_.spawn("drone_3", {testing::swarmsight_binary(), "container", "--drone-id", "3", "--config", cfg},
                        {}, log_path());
  }
  std::string log_path() const { return dir_ + "/drone_3.log"; }
  std::string log() const { return testing::read_file(log_path()); }

  struct Wires {
    testing::TestParticipant tp;
    testing::Injector<Image> depth{tp, "/drone_3/camera/depth/image_raw", runtime::QosPreset::kSensor};
    testing::Injector<Image> gray{tp, "/drone_3/camera/gray/image_raw", runtime::QosPreset::kSensor};
    testing::Injector<CameraInfo> info{tp, "/drone_3/camera/depth/camera_info", runtime::QosPreset::kSensor};
    testing::Probe<DetectionArray> detections{tp, runtime::topics::kDetections, runtime::QosPreset::kEvent};
    testing::Probe<ComponentStatus> status{tp, runtime::topics::kStatus, runtime::QosPreset::kStatus};
    bool matched() const { return depth.matched() > 0 && gray.matched() > 0 && info.matched() > 0; }
  };

  struct FrameOptions {
    std::string depth_encoding = "32FC1";
    bool send_gray = true;
    CameraIntrinsics info;  ///< what camera_info claims (default: the true intrinsics)
    bool truncate_depth = false;
  };

  /// Renders and sends one frame with a fresh stamp; returns the stamp [s].
  double send_frame(Wires& w, const FrameOptions& o) {
    t_ += 1.0 / 15.0;
    renderer_.render(scene_, static_cast<int>(kObserver), p_WB_, R_WB_, frame_);
    w.info.publish(to_camera_info(o.info, t_));
    Image depth = o.depth_encoding == "16UC1" ? to_image(perception::depth_to_mm(frame_.depth_m), "16UC1", t_)
                                              : to_image(frame_.depth_m, "32FC1", t_);
    if (o.truncate_depth) depth.data().pop_back();
    w.depth.publish(depth);
    if (o.send_gray) w.gray.publish(to_image(frame_.gray, "mono8", t_));
    return t_;
  }

  /// Sends frames (each given up to 300 ms to take effect) until done() or max_frames.
  bool send_until(Wires& w, const FrameOptions& o, const std::function<bool()>& done, int max_frames = 80) {
    for (int i = 0; i < max_frames; ++i) {
      send_frame(w, o);
      if (testing::wait_until(done, 300ms)) return true;
    }
    return false;
  }

  /// Every detection of `a` matches a distinct true position within 5 cm + 2 % of range.
  void expect_matches_truth(const DetectionArray& a) {
    ASSERT_EQ(a.detections().size(), truth_B_.size()) << "stamp " << runtime::from_msg_time(a.header().stamp());
    std::set<size_t> used;
    for (const auto& d : a.detections()) {
      const Eigen::Vector3d p(d.position_body().x(), d.position_body().y(), d.position_body().z());
      size_t best = 0;
      for (size_t i = 1; i < truth_B_.size(); ++i)
        if ((truth_B_[i] - p).norm() < (truth_B_[best] - p).norm()) best = i;
      EXPECT_LT((truth_B_[best] - p).norm(), tolerance(truth_B_[best].norm()))
          << "detection at " << p.transpose() << " vs truth " << truth_B_[best].transpose();
      EXPECT_TRUE(used.insert(best).second) << "two detections of one drone";
      EXPECT_EQ(d.target_id(), -1);
      EXPECT_GT(d.confidence(), 0.0f);
      EXPECT_LE(d.confidence(), 1.0f);
      EXPECT_GT(d.box_width(), 0u);
      EXPECT_GT(d.box_height(), 0u);
      Eigen::Matrix3d C;
      for (int i = 0; i < 9; ++i) C(i / 3, i % 3) = d.covariance()[i];
      EXPECT_TRUE(C.isApprox(C.transpose(), 1e-12));
      EXPECT_GT(C.diagonal().minCoeff(), 0.0);
      // Depth noise dominates: the largest variance is along the body x (the ray).
      EXPECT_GT(C(0, 0), C(2, 2));
    }
  }

  std::string dir_;
  runtime::ProcessGroup group_;
  perception::CameraSimParams sim_;
  perception::CameraRenderer renderer_{sim_, perception::CameraMount{}};
  perception::RenderedFrame frame_;
  perception::Scene scene_;
  Eigen::Vector3d p_WB_{0.0, 0.0, 1.5};
  Eigen::Matrix3d R_WB_;
  std::vector<Eigen::Vector3d> truth_B_;
  double t_ = 100.0;
};

TEST_F(DroneDetectorComponent, RenderedImagesInDetectionsAtTheImageStampOut) {
  start("{}");
  Wires w;
  ASSERT_TRUE(testing::wait_until([&] { return w.matched(); }, 15s)) << log();

  for (const std::string enc : {"32FC1", "16UC1"}) {
    FrameOptions o;
    o.depth_encoding = enc;
    o.info = renderer_.intrinsics();
    const double first = t_ + 1e-3;
    // Three arrays from this encoding's frames (frames sent before the
    // subscriptions matched may be lost: best effort).
    auto ours = [&] {
      std::vector<DetectionArray> v;
      for (const auto& a : w.detections.samples())
        if (runtime::from_msg_time(a.header().stamp()) > first) v.push_back(a);
      return v;
    };
    ASSERT_TRUE(send_until(w, o, [&] { return ours().size() >= 3; })) << enc << "\n" << log();
    std::set<int64_t> seen;
    for (const auto& a : ours()) {
      SCOPED_TRACE(enc);
      EXPECT_EQ(a.observer_id(), kObserver);
      EXPECT_EQ(a.header().frame_id(), "drone_3/base_link");
      // The stamp is one of the image stamps sent (1/15 s grid from 100 s), not the receive time.
      const double t = runtime::from_msg_time(a.header().stamp());
      const double k = (t - 100.0) * 15.0;
      EXPECT_NEAR(k, std::round(k), 1e-4) << "stamp " << t << " is not an image stamp";
      EXPECT_LE(t, t_ + 1e-9);
      EXPECT_TRUE(seen.insert(a.header().stamp().sec() * 1000000000LL + a.header().stamp().nanosec()).second)
          << "one array per frame";
      expect_matches_truth(a);
    }
  }
  // Sequence numbers count the published arrays.
  const auto all = w.detections.samples();
  for (size_t i = 1; i < all.size(); ++i) EXPECT_GT(all[i].seq(), all[i - 1].seq());
  // Over UDP, best effort, a 300 KB gray image is lost now and then while its
  // depth image arrives: that frame runs depth-only (classical backend), so
  // only the sum is fixed. Every published array is a processed frame.
  ASSERT_TRUE(w.status.wait_for(
      [&](const auto& v) {
        return counter(v, "arrays_published") == static_cast<int64_t>(w.detections.samples().size());
      },
      5s))
      << describe(w.status.samples());
  const auto st = w.status.samples();
  const auto received = w.detections.samples();
  EXPECT_GE(counter(st, "frames_paired"), 1) << describe(st);
  EXPECT_EQ(counter(st, "frames_paired") + counter(st, "frames_depth_only"), counter(st, "frames_processed"))
      << describe(st);
  EXPECT_EQ(counter(st, "detections"), 2 * static_cast<int64_t>(received.size())) << describe(st);
}

TEST_F(DroneDetectorComponent, WithTheStatesPriorEachDetectionCarriesTheIdOfTheDroneItIs) {
  start("{association_prior: states}");
  Wires w;
  testing::Injector<swarmsight_msgs::msg::DroneState> states(w.tp, runtime::topics::kStates,
                                                             runtime::QosPreset::kState);
  ASSERT_TRUE(testing::wait_until([&] { return w.matched() && states.matched() > 0; }, 15s)) << log();
  // VIO = truth here (no drift): the shared states of drones 3 (observer), 1, 2 at each image stamp.
  auto publish_states = [&](double t) {
    for (const auto& d : scene_.drones) {
      swarmsight_msgs::msg::DroneState s;
      s.header().stamp(runtime::to_msg_time(t));
      s.drone_id(static_cast<uint32_t>(d.id));
      s.pose().position().x(d.p_WD.x());
      s.pose().position().y(d.p_WD.y());
      s.pose().position().z(d.p_WD.z());
      const Eigen::Quaterniond q(d.id == static_cast<int>(kObserver) ? R_WB_ : d.R_WD);
      s.pose().orientation().w(q.w());
      s.pose().orientation().x(q.x());
      s.pose().orientation().y(q.y());
      s.pose().orientation().z(q.z());
      states.publish(s);
    }
  };
  FrameOptions o;
  o.info = renderer_.intrinsics();
  auto with_ids = [&] {
    size_t n = 0;
    for (const auto& a : w.detections.samples())
      n += std::all_of(a.detections().begin(), a.detections().end(), [](const auto& d) { return d.target_id() >= 0; });
    return n;
  };
  bool ok = false;
  for (int i = 0; i < 80 && !ok; ++i) {
    publish_states(t_ + 1.0 / 15.0);
    send_frame(w, o);
    ok = testing::wait_until([&] { return with_ids() >= 2; }, 300ms);
  }
  ASSERT_TRUE(ok) << log();
  for (const auto& a : w.detections.samples()) {
    for (const auto& d : a.detections()) {
      if (d.target_id() < 0) continue;  // an image before the first states arrived
      const Eigen::Vector3d p(d.position_body().x(), d.position_body().y(), d.position_body().z());
      ASSERT_TRUE(d.target_id() == 1 || d.target_id() == 2) << d.target_id();
      EXPECT_LT((p - truth_B_[d.target_id() - 1]).norm(), tolerance(truth_B_[d.target_id() - 1].norm()))
          << "drone " << d.target_id() << " detected at " << p.transpose();
    }
  }
}

TEST_F(DroneDetectorComponent, WrongSizeCameraInfoGivesNoDetectionsAndIsReportedOnStatus) {
  start("{}");
  Wires w;
  ASSERT_TRUE(testing::wait_until([&] { return w.matched(); }, 15s)) << log();

  FrameOptions wrong;
  wrong.info = renderer_.intrinsics();
  wrong.info.width /= 2;
  wrong.info.height /= 2;
  ASSERT_TRUE(send_until(w, wrong, [&] { return counter(w.status.samples(), "drop.camera_info_mismatch") >= 3; }))
      << log();
  // Still the wrong camera_info: a depth frame of the previous phase that is
  // drained after a new camera_info would otherwise be processed with it (the
  // latest camera_info applies). The image check comes first.
  FrameOptions truncated = wrong;
  truncated.truncate_depth = true;
  ASSERT_TRUE(send_until(w, truncated, [&] { return counter(w.status.samples(), "drop.bad_image_size") >= 1; }))
      << log();
  const double last_bad = t_;
  EXPECT_EQ(counter(w.status.samples(), "frames_processed"), 0) << "no bad frame may reach the detector";

  // A correct camera_info makes the same frames work: the probe was listening
  // all along, so the absence of detections above is real.
  FrameOptions good;
  good.info = renderer_.intrinsics();
  ASSERT_TRUE(send_until(w, good, [&] { return !w.detections.samples().empty(); })) << log();
  for (const auto& a : w.detections.samples())
    EXPECT_GT(runtime::from_msg_time(a.header().stamp()), last_bad + 1e-3) << "a detection from a bad frame";
  group_.stop_all(3s);  // the log is complete once the container has exited
  EXPECT_THAT(log(), HasSubstr("dropped input (camera_info_mismatch"));
  EXPECT_THAT(log(), HasSubstr("depth 640x480, camera_info 320x240"));
  EXPECT_THAT(log(), HasSubstr("dropped input (bad_image_size"));
}

TEST_F(DroneDetectorComponent, DepthWithoutGrayRunsDepthOnlyAfterThePairingTimeoutWithTheClassicalBackend) {
  start("{pair_timeout_s: 0.1}");
  Wires w;
  ASSERT_TRUE(testing::wait_until([&] { return w.matched(); }, 15s)) << log();
  FrameOptions o;
  o.info = renderer_.intrinsics();
  o.send_gray = false;
  ASSERT_TRUE(send_until(w, o, [&] { return w.detections.samples().size() >= 2; })) << log();
  for (const auto& a : w.detections.samples()) expect_matches_truth(a);
  ASSERT_TRUE(w.status.wait_for([&](const auto& v) { return counter(v, "frames_depth_only") >= 2; }, 5s));
  EXPECT_EQ(counter(w.status.samples(), "frames_paired"), 0);
  EXPECT_EQ(counter(w.status.samples(), "drop.unpaired_image"), -1) << "depth-only frames are not drops";
}

TEST_F(DroneDetectorComponent, GrayUsingYoloBackendDropsUnpairedDepthAndDetectsOnPairs) {
  // A hand-built YOLOv8-shaped model (tiny_onnx.hpp) whose every anchor
  // outputs one fixed box: 32x32 input, the 640x480 frame letterboxed at
  // scale 0.05 with 4 rows of padding on top. The box, edges at u 291.5 /
  // 351.5 and v 235.5 / 258.5 in the image (half-pixel edges, so float
  // rounding cannot change the 61 x 24 px integer box), covers drone 1 (2 m
  // ahead, centre at pixel (321, 247)) and background only.
  const std::string model = dir_ + "/fixed_box.onnx";
  perception::testing::write_file(
      model, perception::testing::tiny_yolo_uniform_model(32, {16.075f, 16.35f, 3.0f, 1.15f, 0.9f}));
  start("{backend: yolo_onnx, yolo_model_path: " + model +
        ", yolo_input_width: 32, yolo_input_height: 32, pair_timeout_s: 0.1}");
  Wires w;
  ASSERT_TRUE(testing::wait_until([&] { return w.matched(); }, 15s)) << log();

  FrameOptions depth_only;
  depth_only.info = renderer_.intrinsics();
  depth_only.send_gray = false;
  ASSERT_TRUE(send_until(w, depth_only, [&] { return counter(w.status.samples(), "drop.unpaired_image") >= 2; }))
      << log();
  EXPECT_TRUE(w.detections.samples().empty()) << "this backend reads gray: no depth-only frames";
  EXPECT_EQ(counter(w.status.samples(), "frames_processed"), 0);

  FrameOptions pairs;
  pairs.info = renderer_.intrinsics();
  ASSERT_TRUE(send_until(w, pairs, [&] { return w.detections.samples().size() >= 2; })) << log();
  for (const auto& a : w.detections.samples()) {
    ASSERT_EQ(a.detections().size(), 1u);
    const auto& d = a.detections()[0];
    const Eigen::Vector3d p(d.position_body().x(), d.position_body().y(), d.position_body().z());
    EXPECT_LT((p - truth_B_[0]).norm(), tolerance(truth_B_[0].norm())) << p.transpose();
    EXPECT_NEAR(d.confidence(), 0.9f, 1e-6);
    EXPECT_EQ(d.box_width(), 61u);
    EXPECT_EQ(d.box_height(), 24u);
  }
}

TEST_F(DroneDetectorComponent, MissingYoloModelMakesTheContainerExitWithTwoNamingComponentAndPath) {
  const std::string model = dir_ + "/no_such_dir/drone_yolov8.onnx";
  const size_t c = start("{backend: yolo_onnx, yolo_model_path: " + model + "}");
  ASSERT_TRUE(group_.wait_all(15s)) << "container hung on a load error\n" << log();
  EXPECT_EQ(group_.children()[c].exit_code, 2) << log();
  EXPECT_EQ(group_.children()[c].term_signal, 0) << "must not crash";
  EXPECT_THAT(log(), HasSubstr("component 'drone_detector' (drone_detector): constructor failed"));
  EXPECT_THAT(log(), HasSubstr(model));
  EXPECT_THAT(log(), HasSubstr("file not found"));
}

TEST_F(DroneDetectorComponent, UnloadableYoloModelMakesTheContainerExitWithTwoAndTheReason) {
  const std::string model = dir_ + "/garbage.onnx";
  std::ofstream(model) << "this is not an ONNX model";
  const size_t c = start("{backend: yolo_onnx, yolo_model_path: " + model + "}");
  ASSERT_TRUE(group_.wait_all(15s)) << "container hung on a load error\n" << log();
  EXPECT_EQ(group_.children()[c].exit_code, 2) << log();
  EXPECT_EQ(group_.children()[c].term_signal, 0) << "must not crash";
  EXPECT_THAT(log(), HasSubstr("component 'drone_detector' (drone_detector): constructor failed"));
  EXPECT_THAT(log(), HasSubstr(model));
  EXPECT_THAT(log(), HasSubstr("cannot be loaded as ONNX"));
}

}  // namespace
}  // namespace swarmsight
