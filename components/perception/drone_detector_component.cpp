// drone_detector: other drones in this drone's depth + gray images (paper Sec. V).
//
//   @component drone_detector
//   in:  ~/camera/depth/image_raw    sensor_msgs/Image               [sensor]  32FC1 [m] or 16UC1 [mm], 0 = invalid
//   in:  ~/camera/gray/image_raw     sensor_msgs/Image               [sensor]  mono8, same stamp as its depth image
//   in:  ~/camera/depth/camera_info  sensor_msgs/CameraInfo          [sensor]  latest one is used
//   in:  /swarm/states               swarmsight_msgs/DroneState      [state]   only with association_prior: states
//   out: /swarm/detections           swarmsight_msgs/DetectionArray  [event]   only frames with >= 1 detection
//   @endcomponent
//
// Each depth image is paired with the gray image of exactly the same
// header.stamp (they are separate topics). The first of the two to arrive is
// copied into a small per-stream buffer (the runtime hands callbacks a const
// reference to a sample it reuses, so that copy cannot be avoided); the second
// is used in place. Both are wrapped in cv::Mat headers over the message
// bytes, no further copy. An image whose partner has not come within
// `pair_timeout_s` (or that a full buffer pushes out) is unpaired: a depth
// image then runs alone when the backend does not read gray (classical), else
// it is dropped as "unpaired_image"; a lone gray image is always dropped.
//
// The DroneDetector pipeline (backend boxes, the depth rule, the noise model)
// turns a frame into detections p_BT_B with covariance in this drone's body
// frame; they are published with header.stamp = the IMAGE stamp (the drift
// filter looks up the odometry at that time), frame_id "drone_<id>/base_link",
// observer_id = this drone, target_id -1 (anonymous: the image cannot tell
// drones apart; association with the shared odometry is downstream), or,
// with `association_prior: states`, the id of the drone whose shared VIO
// state predicts it (predict_targets + associate_detections: each drone's
// latest /swarm/states sample moved to the image stamp; unmatched stay -1).
//
// A camera that stops (no depth image for `camera_timeout_s`) is reported
// once per silence: drop.camera_stalled and the gauge camera_stalled = 1 until
// the next image (common/stream_watchdog.hpp; docs/reliability.md).
//
// Every rejected frame is a drop(reason) (counted on /swarm/status as
// "drop.<reason>"); see docs/perception.md, "Component", for the list. A YOLO
// backend whose model cannot be used makes the constructor throw, so the
// container reports a load error naming the path and the reason.
#include <algorithm>
#include <atomic>
#include <map>

#include "swarmsight/common/stream_watchdog.hpp"
#include "swarmsight/perception/association.hpp"
#include "swarmsight/perception/drone_detector.hpp"
#include "swarmsight/perception/drone_detector_params.hpp"
#include "swarmsight/perception/image_view.hpp"
#include "swarmsight/perception/stamp_buffer.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;
namespace perception = swarmsight::perception;
using sensor_msgs::msg::CameraInfo;
using sensor_msgs::msg::Image;

class DroneDetectorComponent : public Component {
 public:
  explicit DroneDetectorComponent(ComponentContext ctx)
      : Component(std::move(ctx)),
        params_(load_params<perception::DroneDetectorComponentParams>()),
        // Throws for an unusable YOLO model: the container turns it into a
        // load error "component '...' (drone_detector): constructor failed: <path>: <reason>".
        detector_(perception::make_drone_detector(params_.detector, params_.mount())),
        depth_buffer_(static_cast<size_t>(params_.pair_buffer_frames)),
        gray_buffer_(static_cast<size_t>(params_.pair_buffer_frames)),
        camera_watchdog_(params_.camera_timeout_s) {
    out_ = create_publisher<swarmsight_msgs::msg::DetectionArray>(topics::kDetections, QosPreset::kEvent);
    info_sub_ = create_subscription<CameraInfo>(topics::kCameraInfo, QosPreset::kSensor,
                                                [this](const CameraInfo& m, const MessageInfo&) { on_info(m); });
    depth_sub_ = create_subscription<Image>(topics::kDepthImage, QosPreset::kSensor,
                                            [this](const Image& m, const MessageInfo&) { on_depth(m); });
    gray_sub_ = create_subscription<Image>(topics::kGrayImage, QosPreset::kSensor,
                                           [this](const Image& m, const MessageInfo&) { on_gray(m); });
    // Expiry is checked on arrivals too; the timer covers a stream that stopped.
    create_timer(std::max(0.01, params_.pair_timeout_s / 4.0), [this] {
      expire_unpaired();
      check_camera();
    });
    if (params_.association_prior == "states")
      states_sub_ = create_subscription<swarmsight_msgs::msg::DroneState>(
          topics::kStates, QosPreset::kState,
          [this](const swarmsight_msgs::msg::DroneState& m, const MessageInfo&) { on_state(m); });
    log()->info("backend {} ({} gray), pairing timeout {} s, buffer {} frames", detector_.backend().name(),
                detector_.backend().uses_gray() ? "uses" : "ignores", params_.pair_timeout_s,
                params_.pair_buffer_frames);
  }

  // counters() and summary() may run on the container's executor while this
  // component has a dedicated thread: they read atomics only.
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    return {{"frames_paired", stats_.paired},
            {"frames_depth_only", stats_.depth_only},
            {"frames_processed", stats_.processed},
            {"frames_with_detections", stats_.with_detections},
            {"boxes", stats_.boxes},
            {"detections", stats_.detections},
            {"detections_with_id", stats_.with_id},
            {"arrays_published", out_->published()},
            {"camera_stalled", uint64_t{camera_stalled_.load() ? 1u : 0u}}};
  }
  std::string summary() const override {
    return backend_name_ + ": " + std::to_string(stats_.processed.load()) + " frames processed (" +
           std::to_string(stats_.paired.load()) + " paired, " + std::to_string(stats_.depth_only.load()) +
           " depth-only), " + std::to_string(stats_.with_detections.load()) + " with detections, " +
           std::to_string(stats_.detections.load()) + " detections";
  }

 private:
  static int64_t stamp_ns(const Image& m) {
    return static_cast<int64_t>(m.header().stamp().sec()) * 1000000000LL + m.header().stamp().nanosec();
  }

  void on_state(const swarmsight_msgs::msg::DroneState& m) {
    perception::SharedState s;
    s.id = static_cast<int>(m.drone_id());
    s.t = from_msg_time(m.header().stamp());
    const auto& p = m.pose().position();
    const auto& q = m.pose().orientation();
    s.p_WB = Eigen::Vector3d(p.x(), p.y(), p.z());
    const Eigen::Quaterniond q_WB(q.w(), q.x(), q.y(), q.z());
    s.v_WB = Eigen::Vector3d(m.velocity().x(), m.velocity().y(), m.velocity().z());
    if (!s.p_WB.allFinite() || !s.v_WB.allFinite() || !q_WB.coeffs().allFinite() || q_WB.norm() < 0.5 ||
        m.drone_id() > 100000)
      return drop("bad_state", "shared state of drone " + std::to_string(m.drone_id()) + " with NaN/Inf or a bad id");
    s.R_WB = q_WB.normalized().toRotationMatrix();
    auto it = states_.find(s.id);
    if (it != states_.end() && s.t < it->second.t) return;  // an older sample of a keep-last topic: not news
    states_[s.id] = s;
  }

  void on_info(const CameraInfo& m) {
    K_ = perception::intrinsics_from_camera_info(m.width(), m.height(), m.k());
    have_info_ = true;
  }

  void on_depth(const Image& m) {
    const double t = now();
    if (camera_watchdog_.on_sample(from_msg_time(m.header().stamp()), t).resumed) {
      camera_stalled_ = false;
      log()->info("camera resumed: depth image stamped {:.3f} s", from_msg_time(m.header().stamp()));
    }
    expire_unpaired(t);
    const int64_t s = stamp_ns(m);
    if (auto gray = gray_buffer_.take(s)) {
      process(m, &gray->value);
      return;
    }
    if (auto out = depth_buffer_.put(s, t, m)) unpaired_depth(out->first.value, out->second);
  }

  void on_gray(const Image& m) {
    const double t = now();
    expire_unpaired(t);
    const int64_t s = stamp_ns(m);
    if (auto depth = depth_buffer_.take(s)) {
      process(depth->value, &m);
      return;
    }
    if (auto out = gray_buffer_.put(s, t, m)) unpaired_gray(out->second);
  }

  void check_camera() {
    const double t = now();
    if (camera_watchdog_.check(t) != StreamWatchdog::Event::kStalled) return;
    camera_stalled_ = true;
    drop("camera_stalled", "no depth image for " + std::to_string(camera_watchdog_.silent_for(t)) +
                               " s (camera_timeout_s " + std::to_string(params_.camera_timeout_s) + ")");
  }

  void expire_unpaired() { expire_unpaired(now()); }
  void expire_unpaired(double t) {
    for (auto& e : depth_buffer_.expire(t, params_.pair_timeout_s))
      unpaired_depth(e.value, perception::StampBuffer<Image>::Displacement::kEvicted);
    for (auto& e : gray_buffer_.expire(t, params_.pair_timeout_s)) {
      (void)e;
      unpaired_gray(perception::StampBuffer<Image>::Displacement::kEvicted);
    }
  }

  void unpaired_depth(const Image& depth, perception::StampBuffer<Image>::Displacement why) {
    if (why == perception::StampBuffer<Image>::Displacement::kReplaced)
      return drop("duplicate_stamp", "a second depth image with stamp " + std::to_string(stamp_ns(depth)) + " ns");
    if (detector_.backend().uses_gray())
      return drop("unpaired_image", "depth image " + std::to_string(stamp_ns(depth)) +
                                        " ns without a gray image of the same stamp (backend " + backend_name_ +
                                        " needs gray)");
    process(depth, nullptr);
  }

  void unpaired_gray(perception::StampBuffer<Image>::Displacement why) {
    if (why == perception::StampBuffer<Image>::Displacement::kReplaced)
      return drop("duplicate_stamp", "a second gray image with the same stamp");
    drop("unpaired_image", "gray image without a depth image of the same stamp");
  }

  /// One frame; gray == nullptr: depth-only (the backend ignores gray).
  void process(const Image& depth_msg, const Image* gray_msg) {
    if (!have_info_) return drop("no_camera_info", "no camera_info received yet");
    const auto depth = perception::wrap_image(perception::ImageKind::kDepth, depth_msg.encoding(), depth_msg.width(),
                                              depth_msg.height(), depth_msg.step(), depth_msg.is_bigendian(),
                                              depth_msg.data().data(), depth_msg.data().size());
    if (!depth.ok()) return drop({depth.error, depth.message});
    cv::Mat gray;
    if (gray_msg) {
      const auto g = perception::wrap_image(perception::ImageKind::kGray, gray_msg->encoding(), gray_msg->width(),
                                            gray_msg->height(), gray_msg->step(), gray_msg->is_bigendian(),
                                            gray_msg->data().data(), gray_msg->data().size());
      if (!g.ok()) return drop({g.error, g.message});
      gray = g.mat;
    } else {
      // The backend does not read gray, but the pipeline checks for one of
      // the depth's size: a cached blank image.
      if (blank_gray_.size() != depth.mat.size()) blank_gray_ = cv::Mat::zeros(depth.mat.size(), CV_8UC1);
      gray = blank_gray_;
    }
    // Checked here rather than left to the pipeline's generic size check so
    // the reason tells a stale or wrong camera_info from a bad image pair.
    if (depth.mat.cols != K_.width || depth.mat.rows != K_.height)
      return drop("camera_info_mismatch", "depth " + std::to_string(depth.mat.cols) + "x" +
                                              std::to_string(depth.mat.rows) + ", camera_info " +
                                              std::to_string(K_.width) + "x" + std::to_string(K_.height));
    if (gray.size() != depth.mat.size())
      return drop("image_size_mismatch", "depth " + std::to_string(depth.mat.cols) + "x" +
                                             std::to_string(depth.mat.rows) + ", gray " + std::to_string(gray.cols) +
                                             "x" + std::to_string(gray.rows));

    ++(gray_msg ? stats_.paired : stats_.depth_only);
    const perception::FrameResult r = detector_.process(depth.mat, gray, K_);
    ++stats_.processed;
    stats_.boxes = detector_.counters().boxes;
    if (!r.ok()) return drop({r.status, r.message});
    for (const auto& rej : r.rejected)
      drop(perception::to_string(rej.reason), "box " + std::to_string(rej.box.width) + "x" +
                                                  std::to_string(rej.box.height) + " at (" + std::to_string(rej.box.x) +
                                                  ", " + std::to_string(rej.box.y) + ")");
    if (r.detections.empty()) return;
    ++stats_.with_detections;
    stats_.detections += r.detections.size();
    if (params_.association_prior == "states") {
      std::vector<perception::SharedState> states;
      states.reserve(states_.size());
      for (const auto& [id, st] : states_) states.push_back(st);
      std::vector<perception::Detection> dets = r.detections;
      const auto preds = perception::predict_targets(states, static_cast<int>(drone_id()),
                                                     from_msg_time(depth_msg.header().stamp()),
                                                     params_.association_sigma, params_.association_max_age);
      const auto a = perception::associate_detections(dets, preds, params_.detector.association);
      stats_.with_id += static_cast<uint64_t>(a.assigned);
      return publish(depth_msg, dets);
    }
    publish(depth_msg, r.detections);
  }

  void publish(const Image& depth_msg, const std::vector<perception::Detection>& dets) {
    swarmsight_msgs::msg::DetectionArray a;
    a.header().stamp(depth_msg.header().stamp());
    a.header().frame_id(drone_ns(drone_id()) + "/base_link");
    a.observer_id(drone_id());
    a.seq(++seq_);
    a.detections().reserve(dets.size());
    for (const auto& d : dets) {
      swarmsight_msgs::msg::Detection m;
      m.target_id(d.target_id);
      m.position_body().x(d.p_BT_B.x());
      m.position_body().y(d.p_BT_B.y());
      m.position_body().z(d.p_BT_B.z());
      for (int i = 0; i < 9; ++i) m.covariance()[i] = d.cov_B(i / 3, i % 3);
      m.confidence(static_cast<float>(d.score));
      // The pipeline only keeps boxes overlapping the image; clamp the part outside.
      m.box_x(static_cast<uint32_t>(std::max(0, d.box.x)));
      m.box_y(static_cast<uint32_t>(std::max(0, d.box.y)));
      m.box_width(static_cast<uint32_t>(std::max(0, d.box.width)));
      m.box_height(static_cast<uint32_t>(std::max(0, d.box.height)));
      a.detections().push_back(m);
    }
    out_->publish(a);
  }

  struct Stats {
    std::atomic<uint64_t> paired{0}, depth_only{0}, processed{0}, with_detections{0}, boxes{0}, detections{0},
        with_id{0};
  };

  perception::DroneDetectorComponentParams params_;
  perception::DroneDetector detector_;
  const std::string backend_name_ = detector_.backend().name();
  perception::StampBuffer<Image> depth_buffer_;
  perception::StampBuffer<Image> gray_buffer_;
  StreamWatchdog camera_watchdog_;
  std::atomic<bool> camera_stalled_{false};
  perception::CameraIntrinsics K_;
  bool have_info_ = false;
  cv::Mat blank_gray_;
  uint64_t seq_ = 0;
  Stats stats_;
  std::shared_ptr<Publisher<swarmsight_msgs::msg::DetectionArray>> out_;
  std::shared_ptr<Subscription<CameraInfo>> info_sub_;
  std::shared_ptr<Subscription<Image>> depth_sub_;
  std::shared_ptr<Subscription<Image>> gray_sub_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::DroneState>> states_sub_;
  std::map<int, perception::SharedState> states_;  ///< latest shared state per drone
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::DroneDetectorComponent, "drone_detector")
