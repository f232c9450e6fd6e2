// local_mapper: this drone's known map (OctoMap) for the observation
// executor's safety and visibility checks (paper section V-C, issue 4).
//
//   @component local_mapper
//   in:  ~/obstacles                  sensor_msgs/PointCloud2         [sensor]  obstacle points, frame drone_<id>/odom (W)   (input cloud|both)
//   in:  ~/camera/depth/image_raw     sensor_msgs/Image               [sensor]  32FC1 [m] or 16UC1 [mm], 0 = invalid        (input depth|both)
//   in:  ~/camera/depth/camera_info   sensor_msgs/CameraInfo          [sensor]  latest one is used                           (input depth|both)
//   in:  /swarm/detections            swarmsight_msgs/DetectionArray  [event]   this drone's own detections: boxes to mask   (input depth|both)
//   in:  ~/vio/odometry               nav_msgs/Odometry               [sensor]  sensor pose of each insert
//   shares: local_mapper.known_map    mapping::SharedKnownMap         (blackboard; read by observation_executor)
//   @endcomponent
//
// Owns the SharedKnownMap (swarmsight/mapping/shared_known_map.hpp) and puts
// it on the container blackboard under mapping::kSharedKnownMap in its
// constructor, so the observation_executor of the same container finds it
// whatever the load order. Both inputs go through OctoMap's insertPointCloud
// from the sensor origin, which also clears the free space along every ray.
//
// Clouds: inserted from the drone's VIO position at the cloud's stamp
// (PoseHistory: interpolated, or the nearest sample within `pose_max_age`).
//
// Depth images: the camera pose at the image stamp is the VIO pose at that
// stamp (PoseHistory) times the fixed forward mount (p_BC, R_BC). Every
// pixel_stride-th valid pixel is back-projected (KnownMap::insert_depth);
// the pixels inside the bounding boxes of this drone's own detections of the
// same stamp (observer_id == own id, header.stamp == image stamp), grown by
// drone_mask_margin, are skipped, so another drone is neither mapped as an
// obstacle nor carves free space behind it. The detector publishes only
// frames with a detection, so an image waits up to `detection_wait_s` for its
// detections and is then inserted unmasked; a detection array that comes
// after its image was inserted is counted ("late_detections").
//
// Drops with a reason: clouds in another frame (`wrong_frame`), no pose
// (`no_pose`), malformed clouds, empty clouds, NaN odometry, images before a
// camera_info (`no_camera_info`), bad images (`empty_image`,
// `unsupported_encoding`, `big_endian`, `bad_image_size`), an image whose size
// differs from camera_info (`camera_info_mismatch`).
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>

#include <octomap/OcTree.h>

#include "swarmsight/mapping/cloud_decode.hpp"
#include "swarmsight/mapping/local_mapper_params.hpp"
#include "swarmsight/mapping/pose_history.hpp"
#include "swarmsight/mapping/shared_known_map.hpp"
#include "swarmsight/perception/camera_model.hpp"
#include "swarmsight/perception/image_view.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;

using mapping::LocalMapperParams;  // include/swarmsight/mapping/local_mapper_params.hpp

class LocalMapper : public Component {
 public:
  explicit LocalMapper(ComponentContext ctx) : Component(std::move(ctx)) {
    params_ = load_params<LocalMapperParams>();
    frame_ = drone_ns(drone_id()) + "/odom";
    poses_ = mapping::PoseHistory(params_.glue.pose_history_s);
    p_BC_ = Eigen::Vector3d(params_.glue.p_BC[0], params_.glue.p_BC[1], params_.glue.p_BC[2]);
    R_BC_ = perception::forward_camera_R_BC();
    shared_ = std::make_shared<mapping::SharedKnownMap>(params_.map);
    share(mapping::kSharedKnownMap, shared_, "mapping::SharedKnownMap");
    if (params_.glue.use_cloud())
      cloud_ = create_subscription<sensor_msgs::msg::PointCloud2>(
          topics::kObstacles, QosPreset::kSensor,
          [this](const sensor_msgs::msg::PointCloud2& m, const MessageInfo&) { on_cloud(m); });
    if (params_.glue.use_depth()) {
      info_sub_ = create_subscription<sensor_msgs::msg::CameraInfo>(
          topics::kCameraInfo, QosPreset::kSensor,
          [this](const sensor_msgs::msg::CameraInfo& m, const MessageInfo&) { on_info(m); });
      depth_sub_ = create_subscription<sensor_msgs::msg::Image>(
          topics::kDepthImage, QosPreset::kSensor,
          [this](const sensor_msgs::msg::Image& m, const MessageInfo&) { on_depth(m); });
      if (params_.glue.mask_drones) {
        det_sub_ = create_subscription<swarmsight_msgs::msg::DetectionArray>(
            topics::kDetections, QosPreset::kEvent,
            [this](const swarmsight_msgs::msg::DetectionArray& m, const MessageInfo&) { on_detections(m); });
        // Images whose detections never come are inserted by this timer.
        create_timer(0.02, [this] { flush_pending(); });
      }
    }
    odom_ = create_subscription<nav_msgs::msg::Odometry>(
        topics::kVioOdometry, QosPreset::kSensor,
        [this](const nav_msgs::msg::Odometry& m, const MessageInfo&) { on_odom(m); });
    log()->info("input {}{}", params_.glue.input,
                params_.glue.use_depth() ? (params_.glue.mask_drones ? ", detected drones masked" : ", no masking")
                                         : "");
  }

  // May run on another executor thread: atomics, and the map under its lock.
  std::string summary() const override {
    std::lock_guard<std::mutex> lock(shared_->mu);
    return std::to_string(stats_.clouds.load()) + " clouds (" + std::to_string(stats_.cloud_points.load()) +
           " points), " + std::to_string(stats_.depth_frames.load()) + " depth images (" +
           std::to_string(stats_.depth_masked_frames.load()) + " with drones masked, " +
           std::to_string(stats_.depth_points.load()) + " points, " + std::to_string(stats_.pixels_masked.load()) +
           " pixels masked, " + std::to_string(stats_.self_freed.load()) + " voxels freed around the body), " +
           std::to_string(shared_->map.leaf_count()) + " octree leaves";
  }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    return {{"clouds_inserted", stats_.clouds},
            {"points_inserted", stats_.cloud_points},
            {"depth_frames_inserted", stats_.depth_frames},
            {"depth_frames_masked", stats_.depth_masked_frames},
            {"depth_points_inserted", stats_.depth_points},
            {"depth_pixels_masked", stats_.pixels_masked},
            {"self_freed_voxels", stats_.self_freed},
            {"depth_insert_us_mean", stats_.depth_frames ? stats_.depth_insert_us / stats_.depth_frames : 0}};
  }

  void on_shutdown() override {
    if (params_.glue.save_map_path.empty()) return;
    std::lock_guard<std::mutex> lock(shared_->mu);
    if (shared_->map.octree().writeBinaryConst(params_.glue.save_map_path))
      log()->info("map written to {} ({} leaves)", params_.glue.save_map_path, shared_->map.leaf_count());
    else
      log()->error("could not write the map to {}", params_.glue.save_map_path);
  }

 private:
  struct PendingDepth {
    int64_t stamp_ns = 0;
    double t = 0.0;        ///< [s] image stamp
    double arrival = 0.0;  ///< [s] component clock
    cv::Mat depth;         ///< owned copy (the runtime reuses the sample's buffer)
    mapping::PinholeIntrinsics K;
  };

  static int64_t to_ns(const builtin_interfaces::msg::Time& s) {
    return static_cast<int64_t>(s.sec()) * 1000000000LL + s.nanosec();
  }

  void on_odom(const nav_msgs::msg::Odometry& m) {
    const auto& p = m.pose().pose().position();
    const auto& q = m.pose().pose().orientation();
    if (!poses_.add(from_msg_time(m.header().stamp()), Eigen::Vector3d(p.x(), p.y(), p.z()),
                    Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()))) {
      drop("nan_odometry", "VIO odometry with NaN/Inf or a zero quaternion");
      return;
    }
    // The drone's body is where its newest odometry says, which is where the
    // executor checks safety; depth images are inserted up to
    // detection_wait_s later than that (0.5 m at 1 m/s), so the body box
    // follows the odometry, not the images. Every 5 cm moved.
    // Depth input only: with clouds (input cloud|both) the simulator's
    // all-round obstacle rays already clear the body's neighbourhood.
    if (params_.glue.input != "depth" || params_.glue.self_free_radius <= 0.0) return;
    const Eigen::Vector3d p_WB(p.x(), p.y(), p.z());
    if (have_freed_ && (p_WB - p_WB_freed_).norm() < 0.05) return;
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(params_.glue.self_free_radius);
    std::lock_guard<std::mutex> lock(shared_->mu);
    stats_.self_freed += shared_->map.free_unknown_box(p_WB - half, p_WB + half);
    p_WB_freed_ = p_WB;
    have_freed_ = true;
  }

  void on_cloud(const sensor_msgs::msg::PointCloud2& m) {
    if (m.header().frame_id() != frame_)
      return drop("wrong_frame", "cloud in frame '" + m.header().frame_id() + "', expected '" + frame_ + "'");
    const double t = from_msg_time(m.header().stamp());
    const auto pose = poses_.at(t, params_.glue.pose_max_age);
    if (!pose)
      return drop("no_pose", "no VIO odometry within " + std::to_string(params_.glue.pose_max_age) +
                                 " s of the cloud stamp " + std::to_string(t));
    mapping::CloudLayout layout;
    layout.height = m.height();
    layout.width = m.width();
    layout.point_step = m.point_step();
    layout.row_step = m.row_step();
    layout.is_bigendian = m.is_bigendian();
    for (const auto& f : m.fields()) layout.fields.push_back({f.name(), f.offset(), f.datatype(), f.count()});
    auto decoded = mapping::decode_xyz(layout, m.data().data(), m.data().size());
    if (!decoded.ok()) return drop("malformed_cloud_" + decoded.error, decoded.detail);
    if (decoded.points.empty()) return drop("empty_cloud", "cloud without points");
    mapping::InsertResult r;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      r = shared_->map.insert_point_cloud(decoded.points, pose->p_WB);
      if (r.ok() && r.points_inserted > 0) {
        ++shared_->inserts;
        shared_->t_last_insert = t;
      }
    }
    if (r.pixels_invalid > 0)
      drop("invalid_points", std::to_string(r.pixels_invalid) + " NaN/Inf points skipped");
    if (!r.ok()) return drop({r.error, std::string("cloud not inserted: ") + mapping::describe(r.error)});
    ++stats_.clouds;
    stats_.cloud_points += r.points_inserted;
  }

  void on_info(const sensor_msgs::msg::CameraInfo& m) {
    info_K_ = perception::intrinsics_from_camera_info(m.width(), m.height(), m.k());
    have_info_ = true;
  }

  void on_depth(const sensor_msgs::msg::Image& m) {
    if (!have_info_) return drop("no_camera_info", "depth image before any camera_info");
    const auto w = perception::wrap_image(perception::ImageKind::kDepth, m.encoding(), m.width(), m.height(),
                                          m.step(), m.is_bigendian(), m.data().data(), m.data().size());
    if (!w.ok()) return drop({w.error, w.message});
    if (w.mat.cols != info_K_.width || w.mat.rows != info_K_.height)
      return drop("camera_info_mismatch", "depth " + std::to_string(w.mat.cols) + "x" + std::to_string(w.mat.rows) +
                                              ", camera_info " + std::to_string(info_K_.width) + "x" +
                                              std::to_string(info_K_.height));
    PendingDepth p;
    p.stamp_ns = to_ns(m.header().stamp());
    p.t = from_msg_time(m.header().stamp());
    p.arrival = now();
    p.depth = w.mat.clone();
    p.K = {info_K_.fx, info_K_.fy, info_K_.cx, info_K_.cy};
    if (!params_.glue.mask_drones) return insert(p, nullptr);
    pending_.push_back(std::move(p));
    // A full buffer inserts its oldest image now, with whatever is known.
    while (pending_.size() > static_cast<size_t>(params_.glue.depth_buffer_frames)) {
      insert(pending_.front(), boxes_for(pending_.front().stamp_ns));
      pending_.pop_front();
    }
    flush_pending();
  }

  void on_detections(const swarmsight_msgs::msg::DetectionArray& a) {
    if (a.observer_id() != drone_id()) return;  // other drones' detections: not ours to mask
    const int64_t s = to_ns(a.header().stamp());
    for (int64_t u : unmasked_)
      if (u == s)
        return drop("late_detections", "detections of stamp " + std::to_string(s) +
                                           " ns arrived after its depth image was inserted unmasked");
    auto& boxes = boxes_[s];
    boxes.clear();
    for (const auto& d : a.detections())
      if (d.box_width() > 0 && d.box_height() > 0)
        boxes.emplace_back(static_cast<int>(d.box_x()), static_cast<int>(d.box_y()), static_cast<int>(d.box_width()),
                           static_cast<int>(d.box_height()));
    while (boxes_.size() > kMaxBoxStamps) boxes_.erase(boxes_.begin());  // oldest stamps first
    flush_pending();
  }

  const std::vector<cv::Rect>* boxes_for(int64_t stamp_ns) const {
    auto it = boxes_.find(stamp_ns);
    return it == boxes_.end() ? nullptr : &it->second;
  }

  /// Inserts every pending image whose detections are here or whose wait is over.
  void flush_pending() {
    const double t_now = now();
    for (auto it = pending_.begin(); it != pending_.end();) {
      const auto* boxes = boxes_for(it->stamp_ns);
      if (boxes || t_now - it->arrival >= params_.glue.detection_wait_s) {
        insert(*it, boxes);
        it = pending_.erase(it);
      } else {
        ++it;
      }
    }
  }

  void insert(const PendingDepth& p, const std::vector<cv::Rect>* boxes) {
    if (params_.glue.mask_drones && !boxes) {
      unmasked_.push_back(p.stamp_ns);
      while (unmasked_.size() > kMaxBoxStamps) unmasked_.pop_front();
    }
    const auto pose = poses_.at(p.t, params_.glue.pose_max_age);
    if (!pose)
      return drop("no_pose", "no VIO odometry within " + std::to_string(params_.glue.pose_max_age) +
                                 " s of the depth image stamp " + std::to_string(p.t));
    const Eigen::Matrix3d R_WB = pose->q_WB.toRotationMatrix();
    const Eigen::Matrix3d R_WC = R_WB * R_BC_;
    const Eigen::Vector3d p_WC = pose->p_WB + R_WB * p_BC_;
    static const std::vector<cv::Rect> kNone;
    const auto t0 = std::chrono::steady_clock::now();
    mapping::InsertResult r;
    {
      std::lock_guard<std::mutex> lock(shared_->mu);
      r = shared_->map.insert_depth(p.depth, p.K, R_WC, p_WC, boxes ? *boxes : kNone);
      if (r.ok() && r.points_inserted > 0) {
        ++shared_->inserts;
        shared_->t_last_insert = p.t;
      }
    }
    const auto us = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);
    if (!r.ok()) return drop({r.error, std::string("depth image not inserted: ") + mapping::describe(r.error)});
    ++stats_.depth_frames;
    if (boxes && !boxes->empty()) ++stats_.depth_masked_frames;
    stats_.depth_points += r.points_inserted;
    stats_.pixels_masked += r.pixels_masked;
    stats_.depth_insert_us += static_cast<uint64_t>(us.count());
  }

  static constexpr size_t kMaxBoxStamps = 64;

  struct Stats {
    std::atomic<uint64_t> clouds{0}, cloud_points{0}, depth_frames{0}, depth_masked_frames{0}, depth_points{0},
        pixels_masked{0}, depth_insert_us{0}, self_freed{0};
  };

  LocalMapperParams params_;
  std::string frame_;
  Eigen::Vector3d p_BC_;
  Eigen::Matrix3d R_BC_;
  std::shared_ptr<mapping::SharedKnownMap> shared_;
  std::shared_ptr<Subscription<sensor_msgs::msg::PointCloud2>> cloud_;
  std::shared_ptr<Subscription<sensor_msgs::msg::CameraInfo>> info_sub_;
  std::shared_ptr<Subscription<sensor_msgs::msg::Image>> depth_sub_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::DetectionArray>> det_sub_;
  std::shared_ptr<Subscription<nav_msgs::msg::Odometry>> odom_;
  mapping::PoseHistory poses_;
  Eigen::Vector3d p_WB_freed_ = Eigen::Vector3d::Zero();  ///< where the body box was last freed
  bool have_freed_ = false;
  perception::CameraIntrinsics info_K_;
  bool have_info_ = false;
  std::deque<PendingDepth> pending_;
  std::map<int64_t, std::vector<cv::Rect>> boxes_;  ///< own detection boxes by stamp [ns]
  std::deque<int64_t> unmasked_;                   ///< stamps inserted without boxes (late-detection check)
  Stats stats_;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::LocalMapper, "local_mapper")
