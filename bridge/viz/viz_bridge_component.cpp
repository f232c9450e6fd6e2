// viz_bridge: the swarm in rviz2 / Foxglove.
//
//   @component viz_bridge
//   in:  /swarm/states            swarmsight_msgs/DroneState       [state]           VIO positions
//   in:  /swarm/drift             swarmsight_msgs/DriftEstimate    [reliable_state]  drift + 3x3 covariance per drone
//   in:  /swarm/observation_tasks swarmsight_msgs/ObservationTask  [command]         observer -> target
//   in:  /swarm/task_status       swarmsight_msgs/TaskStatus       [event]           done / rejected / aborted
//   out: /swarm/markers           visualization_msgs/MarkerArray   [viz]             reliable, volatile, keep last 10
//   @endcomponent
//
// The viz preset is a reliable, volatile writer: it matches rviz2's default
// (reliable) MarkerArray subscription and `ros2 topic echo` (best effort or
// reliable). Markers are described in marker_builder.hpp; the corrected
// odometry with covariance per drone is the localization_corrector's
// /drone_<id>/odometry, not repeated here.
#include "swarmsight/viz/marker_builder.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;

class VizBridge : public Component {
 public:
  explicit VizBridge(ComponentContext ctx) : Component(std::move(ctx)), builder_(load_params<viz::VizParams>()) {
    params_ = load_params<viz::VizParams>();
    out_ = create_publisher<visualization_msgs::msg::MarkerArray>(topics::kMarkers, QosPreset::kViz);
    states_ = create_subscription<swarmsight_msgs::msg::DroneState>(
        topics::kStates, QosPreset::kState, [this](const swarmsight_msgs::msg::DroneState& m, const MessageInfo&) {
          count(builder_.on_state(m, now()), "state");
        });
    drift_ = create_subscription<swarmsight_msgs::msg::DriftEstimate>(
        topics::kDrift, QosPreset::kReliableState,
        [this](const swarmsight_msgs::msg::DriftEstimate& m, const MessageInfo&) {
          count(builder_.on_drift(m), "drift");
        });
    tasks_ = create_subscription<swarmsight_msgs::msg::ObservationTask>(
        topics::kObservationTasks, QosPreset::kCommand,
        [this](const swarmsight_msgs::msg::ObservationTask& m, const MessageInfo&) { builder_.on_task(m, now()); });
    status_ = create_subscription<swarmsight_msgs::msg::TaskStatus>(
        topics::kTaskStatus, QosPreset::kEvent,
        [this](const swarmsight_msgs::msg::TaskStatus& m, const MessageInfo&) { builder_.on_task_status(m); });
    create_timer(1.0 / params_.rate_hz, [this] { tick(); });
  }

  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    return {{"published", out_->published()}, {"open_tasks", builder_.open_tasks()}};
  }
  std::string summary() const override {
    return "published " + std::to_string(out_->published()) + " marker arrays (" + std::to_string(markers_) +
           " markers) in frame " + params_.frame_id;
  }

 private:
  void count(viz::Input r, const char* what) {
    if (r != viz::Input::kOk) drop(std::string(what) + "_" + viz::to_string(r));
  }
  void tick() {
    auto a = builder_.build(now());
    if (a.markers().empty()) return;
    markers_ += a.markers().size();
    out_->publish(a);
  }

  viz::VizParams params_;
  viz::MarkerBuilder builder_;
  uint64_t markers_ = 0;
  std::shared_ptr<Publisher<visualization_msgs::msg::MarkerArray>> out_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::DroneState>> states_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::DriftEstimate>> drift_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::ObservationTask>> tasks_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::TaskStatus>> status_;
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::VizBridge, "viz_bridge")
