// camera_sim: the simulated depth + gray camera of one drone (issue 5).
//
//   @component camera_sim
//   in:  /sim/ground_truth                          swarmsight_msgs/DroneState  [state]   true pose of every drone, frame "world", header.stamp = sim time
//   out: /drone_<drone>/camera/depth/image_raw      sensor_msgs/Image           [sensor]  16UC1 [mm] or 32FC1 [m], 0 = invalid
//   out: /drone_<drone>/camera/gray/image_raw       sensor_msgs/Image           [sensor]  mono8, same stamp
//   out: /drone_<drone>/camera/depth/camera_info    sensor_msgs/CameraInfo      [sensor]  same stamp, one per frame
//   @endcomponent
//
// Loaded into the SIMULATOR's container, one instance per drone: the
// container's drone id is the simulator's, so the topics are built from the
// `drone` parameter, not from "~". At `rate_hz` of the component clock (sim
// time when the container runs with use_sim_time) it renders, from the latest
// truth of drone `drone`, the scenario's seeded forest (the same trunks as
// sim::generate_forest gives the world simulator), the ground, and every other
// drone at its latest truth moved to the observer's truth time (TruthTable).
// Every image's header.stamp is that truth time (the instant the pose is
// true), frame_id "drone_<drone>/camera" (optical frame, z forward).
//
// Drops (Component::drop, counted "drop.<reason>" on /swarm/status): truth
// samples with NaN/Inf ("nan_truth"), a non-rotation quaternion
// ("bad_orientation"), an id outside the scenario's drones ("unknown_drone"),
// older than that drone's latest ("out_of_order_truth"), another frame than
// "world" ("wrong_frame"); frames not rendered because there is no truth of
// this drone yet ("no_truth") or it is older than truth_max_age ("stale_truth");
// other drones left out of a frame for the same age rule ("stale_other_truth").
// A missing or malformed scenario makes the constructor throw (load error
// naming the file). Render time per frame is measured (steady clock) and
// reported in counters() and summary().
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "swarmsight/perception/camera_renderer.hpp"
#include "swarmsight/perception/camera_sim_params.hpp"
#include "swarmsight/perception/scenario_scene.hpp"
#include "swarmsight/perception/truth_table.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;
namespace perception = swarmsight::perception;
using sensor_msgs::msg::CameraInfo;
using sensor_msgs::msg::Image;

class CameraSimComponent : public Component {
 public:
  explicit CameraSimComponent(ComponentContext ctx)
      : Component(std::move(ctx)),
        params_(load_params<perception::CameraSimComponentParams>()),
        renderer_(params_.renderer_params(), params_.sim.camera.mount()) {
    int known_drones = 0;
    if (!params_.scenario.empty()) {
      // Throws params::ParamError naming the file: the container reports a load error.
      const auto world = perception::load_scenario_world(params_.scenario, static_cast<uint64_t>(params_.seed));
      scene_.trees = world.trees;
      known_drones = world.drones;
      forest_seed_ = world.seed;
    }
    truth_ = perception::TruthTable(known_drones);
    scene_.ground = params_.ground;
    scene_.ground_z = 0.0;
    semi_axes_ = Eigen::Vector3d(params_.drone_semi_axes[0], params_.drone_semi_axes[1], params_.drone_semi_axes[2]);
    camera_frame_ = drone_ns(static_cast<uint32_t>(params_.drone)) + "/camera";

    const std::string ns = "/" + drone_ns(static_cast<uint32_t>(params_.drone));
    depth_out_ = create_publisher<Image>(ns + "/camera/depth/image_raw", QosPreset::kSensor);
    gray_out_ = create_publisher<Image>(ns + "/camera/gray/image_raw", QosPreset::kSensor);
    info_out_ = create_publisher<CameraInfo>(ns + "/camera/depth/camera_info", QosPreset::kSensor);
    truth_sub_ = create_subscription<swarmsight_msgs::msg::DroneState>(
        topics::kGroundTruth, QosPreset::kState,
        [this](const swarmsight_msgs::msg::DroneState& m, const MessageInfo&) { on_truth(m); });
    create_timer(1.0 / params_.sim.rate_hz, [this] { tick(); });
    fill_static_messages();
    log()->info("camera of drone {}: {}x{} at {} Hz, {} trees ({}), depth {}", params_.drone,
                params_.sim.camera.width, params_.sim.camera.height, params_.sim.rate_hz, scene_.trees.size(),
                params_.scenario.empty() ? std::string("no scenario")
                                         : params_.scenario + ", seed " + std::to_string(forest_seed_),
                params_.encoding);
  }

  // counters()/summary() may run on another executor thread: atomics only.
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    const uint64_t n = stats_.frames.load();
    return {{"frames_published", n},
            {"truth_received", stats_.truth.load()},
            {"frames_skipped_same_truth", stats_.same_truth.load()},
            {"render_us_last", stats_.render_us_last.load()},
            {"render_us_mean", n ? stats_.render_us_sum.load() / n : 0},
            {"render_us_max", stats_.render_us_max.load()},
            {"frame_us_mean", n ? stats_.frame_us_sum.load() / n : 0},
            {"frame_us_max", stats_.frame_us_max.load()}};
  }
  std::string summary() const override {
    const uint64_t n = stats_.frames.load();
    char buf[200];
    std::snprintf(buf, sizeof buf, "drone %d: %llu frames, render mean %.2f ms (max %.2f), frame mean %.2f ms (max %.2f)",
                  params_.drone, static_cast<unsigned long long>(n),
                  n ? 1e-3 * double(stats_.render_us_sum.load()) / double(n) : 0.0, 1e-3 * stats_.render_us_max.load(),
                  n ? 1e-3 * double(stats_.frame_us_sum.load()) / double(n) : 0.0, 1e-3 * stats_.frame_us_max.load());
    return buf;
  }

 private:
  void on_truth(const swarmsight_msgs::msg::DroneState& m) {
    ++stats_.truth;
    if (m.header().frame_id() != "world")
      return drop("wrong_frame", "ground truth of drone " + std::to_string(m.drone_id()) + " in frame '" +
                                     m.header().frame_id() + "', expected 'world'");
    perception::DroneTruth s;
    s.id = m.drone_id() > 0x7fffffffu ? -1 : static_cast<int>(m.drone_id());
    s.t = from_msg_time(m.header().stamp());
    const auto& p = m.pose().position();
    const auto& q = m.pose().orientation();
    s.p_WB = Eigen::Vector3d(p.x(), p.y(), p.z());
    s.q_WB = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
    s.v_WB = Eigen::Vector3d(m.velocity().x(), m.velocity().y(), m.velocity().z());
    const perception::TruthError e = truth_.update(s);
    if (e != perception::TruthError::kOk)
      drop(perception::to_string(e),
           "ground truth of drone " + std::to_string(m.drone_id()) + " at t = " + std::to_string(s.t) + " s");
  }

  void tick() {
    const perception::DroneTruth* own = truth_.latest(params_.drone);
    if (!own) return drop("no_truth", "no ground truth of drone " + std::to_string(params_.drone) + " yet");
    const double t_now = now();
    if (t_now - own->t > params_.truth_max_age)
      return drop("stale_truth", "truth of drone " + std::to_string(params_.drone) + " is " +
                                     std::to_string(t_now - own->t) + " s old (limit " +
                                     std::to_string(params_.truth_max_age) + " s)");
    // The same truth again (the simulator paused or is slower than the
    // camera): a second frame with the same stamp would be a duplicate.
    if (rendered_any_ && own->t == last_t_) {
      ++stats_.same_truth;
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const int stale = truth_.drones_at(own->t, params_.truth_max_age, params_.drone, semi_axes_, scene_.drones);
    if (stale > 0) drop("stale_other_truth", std::to_string(stale) + " drone(s) not drawn: truth too far from the frame time");
    renderer_.render(scene_, params_.drone, own->p_WB, own->q_WB.toRotationMatrix(), frame_);
    const auto t1 = std::chrono::steady_clock::now();
    publish(own->t);
    const auto t2 = std::chrono::steady_clock::now();
    rendered_any_ = true;
    last_t_ = own->t;
    record(std::chrono::duration_cast<std::chrono::microseconds>(t1 - t0).count(),
           std::chrono::duration_cast<std::chrono::microseconds>(t2 - t0).count());
  }

  void publish(double t) {
    const auto stamp = to_msg_time(t);
    info_.header().stamp(stamp);
    info_out_->publish(info_);

    depth_.header().stamp(stamp);
    if (params_.encoding == "16UC1") {
      depth_mm_ = perception::depth_to_mm(frame_.depth_m);
      assign(depth_, depth_mm_);
    } else {
      assign(depth_, frame_.depth_m);
    }
    depth_out_->publish(depth_);

    gray_.header().stamp(stamp);
    assign(gray_, frame_.gray);
    gray_out_->publish(gray_);
    ++stats_.frames;
  }

  static void assign(Image& img, const cv::Mat& m) {
    // Continuous (freshly created) Mats: step = cols * pixel size.
    img.step(static_cast<uint32_t>(m.step[0]));
    img.data().assign(m.datastart, m.dataend);
  }

  void fill_static_messages() {
    const perception::CameraIntrinsics K = renderer_.intrinsics();
    for (Image* img : {&depth_, &gray_}) {
      img->header().frame_id(camera_frame_);
      img->width(static_cast<uint32_t>(K.width));
      img->height(static_cast<uint32_t>(K.height));
      img->is_bigendian(0);
    }
    depth_.encoding(params_.encoding);
    gray_.encoding("mono8");
    info_.header().frame_id(camera_frame_);
    info_.width(static_cast<uint32_t>(K.width));
    info_.height(static_cast<uint32_t>(K.height));
    info_.distortion_model("plumb_bob");
    info_.d(std::vector<double>(5, 0.0));  // rendered images are undistorted
    info_.k({K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0});
    info_.r({1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0});
    info_.p({K.fx, 0.0, K.cx, 0.0, 0.0, K.fy, K.cy, 0.0, 0.0, 0.0, 1.0, 0.0});
  }

  void record(int64_t render_us, int64_t frame_us) {
    const auto r = static_cast<uint64_t>(std::max<int64_t>(0, render_us));
    const auto f = static_cast<uint64_t>(std::max<int64_t>(0, frame_us));
    stats_.render_us_last = r;
    stats_.render_us_sum += r;
    stats_.frame_us_sum += f;
    if (r > stats_.render_us_max) stats_.render_us_max = r;
    if (f > stats_.frame_us_max) stats_.frame_us_max = f;
  }

  struct Stats {
    std::atomic<uint64_t> frames{0}, truth{0}, same_truth{0};
    std::atomic<uint64_t> render_us_last{0}, render_us_sum{0}, render_us_max{0}, frame_us_sum{0}, frame_us_max{0};
  };

  perception::CameraSimComponentParams params_;
  perception::CameraRenderer renderer_;
  perception::TruthTable truth_;
  perception::Scene scene_;
  perception::RenderedFrame frame_;
  cv::Mat depth_mm_;
  Eigen::Vector3d semi_axes_;
  std::string camera_frame_;
  uint64_t forest_seed_ = 0;
  bool rendered_any_ = false;
  double last_t_ = 0.0;
  Image depth_, gray_;
  CameraInfo info_;
  Stats stats_;
  std::shared_ptr<Publisher<Image>> depth_out_;
  std::shared_ptr<Publisher<Image>> gray_out_;
  std::shared_ptr<Publisher<CameraInfo>> info_out_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::DroneState>> truth_sub_;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::CameraSimComponent, "camera_sim")
