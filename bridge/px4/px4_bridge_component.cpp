// px4_bridge: a PX4 flight controller on the DDS graph (uXRCE-DDS agent, no ROS).
//
//   @component px4_bridge
//   in:  /fmu/out/vehicle_odometry     px4_msgs/VehicleOdometry     [sensor]  NED/FRD, us since PX4 boot
//   in:  /fmu/out/vehicle_status_v1    px4_msgs/VehicleStatus       [sensor]  nav_state: offboard or not
//   in:  ~/px4/trajectory_setpoint     px4_msgs/TrajectorySetpoint  [sensor]  the user's planner (NED)
//   in:  ~/yaw_command                 swarmsight_msgs/YawCommand   [command] observation_executor
//   out: ~/vio/odometry                nav_msgs/Odometry            [sensor]  ENU/FLU, our clock, covariance
//   out: /fmu/in/trajectory_setpoint   px4_msgs/TrajectorySetpoint  [sensor]  user's, yaw merged when observing
//   out: /fmu/in/offboard_control_mode px4_msgs/OffboardControlMode [sensor]  heartbeat (offboard_heartbeat)
//   shares: px4_bridge.vio_resets      VioResetLog  (blackboard; state_publisher puts the count on /swarm/states)
//   @endcomponent
//
// QoS as PX4's agent has it (PX4-Autopilot src/modules/uxrce_dds_client/
// utilities.hpp): PX4's writers (/fmu/out/...) are best effort, transient
// local, keep last; its readers (/fmu/in/...) best effort, volatile, keep last.
// The sensor preset (best effort, volatile, keep last 5) matches both: a
// volatile reader takes a transient-local writer's samples, a best-effort
// writer is what a best-effort reader needs (a reliable one would match too,
// but retransmissions to a flight controller at 50 Hz only add latency).
// The topic names are parameters (PX4 releases and UXRCE_DDS_NS change them).
//
// In: every VehicleOdometry becomes nav_msgs/Odometry on ~/vio/odometry in W =
// ENU, B = FLU (frames.hpp), stamped on our clock through the measured PX4
// clock offset (clock_map.hpp), the pose covariance from PX4's variances; a
// change of reset_counter is a VIO reset: counted (vio_resets), logged and
// recorded in the VioResetLog, which state_publisher sends with the states so
// the leader re-initialises that drone (leader_fusion.hpp).
// Out (setpoint_gate.hpp): the user's set-points forwarded, with the observation
// yaw merged in while a YawCommand is live; nothing while PX4 is not in offboard;
// every refusal counted with its reason.
#include <array>
#include <atomic>
#include <cmath>
#include <memory>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/common/vio_reset_log.hpp"
#include "swarmsight/px4/clock_map.hpp"
#include "swarmsight/px4/frames.hpp"
#include "swarmsight/px4/px4_bridge_params.hpp"
#include "swarmsight/px4/setpoint_gate.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;
using px4::Px4BridgeParams;

namespace {
px4::Setpoint from_msg(const px4_msgs::msg::TrajectorySetpoint& m) {
  px4::Setpoint s;
  s.timestamp_us = m.timestamp();
  s.position = m.position();
  s.velocity = m.velocity();
  s.acceleration = m.acceleration();
  s.jerk = m.jerk();
  s.yaw = m.yaw();
  s.yawspeed = m.yawspeed();
  return s;
}
px4_msgs::msg::TrajectorySetpoint to_msg(const px4::Setpoint& s) {
  px4_msgs::msg::TrajectorySetpoint m;
  m.timestamp(s.timestamp_us);
  m.position(s.position);
  m.velocity(s.velocity);
  m.acceleration(s.acceleration);
  m.jerk(s.jerk);
  m.yaw(s.yaw);
  m.yawspeed(s.yawspeed);
  return m;
}
Eigen::Vector3d vec(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }
}  // namespace

class Px4Bridge : public Component {
 public:
  explicit Px4Bridge(ComponentContext ctx) : Component(std::move(ctx)) {
    params_ = load_params<Px4BridgeParams>();
    px4::SetpointGateParams g;
    g.omega = params_.omega;
    g.stale_setpoint_s = params_.stale_setpoint_s;
    g.yaw_lifespan_s = params_.yaw_lifespan_s;
    g.status_timeout_s = params_.status_timeout_s;
    g.hold = params_.hold;
    gate_ = std::make_unique<px4::SetpointGate>(g);
    px4::ClockMapParams cp;
    cp.window_s = params_.clock_window_s;
    cp.measure = params_.clock == "measured";
    clock_map_ = px4::ClockMap(cp);
    resets_ = std::make_shared<VioResetLog>();
    share(VioResetLog::kName, resets_, "VioResetLog");

    vio_ = create_publisher<nav_msgs::msg::Odometry>(topics::kVioOdometry, QosPreset::kSensor);
    setpoints_ = create_publisher<px4_msgs::msg::TrajectorySetpoint>(params_.setpoint_topic, QosPreset::kSensor);
    offboard_mode_ =
        create_publisher<px4_msgs::msg::OffboardControlMode>(params_.offboard_mode_topic, QosPreset::kSensor);
    odom_in_ = create_subscription<px4_msgs::msg::VehicleOdometry>(
        params_.odometry_topic, QosPreset::kSensor,
        [this](const px4_msgs::msg::VehicleOdometry& m, const MessageInfo&) { on_odometry(m); });
    status_in_ = create_subscription<px4_msgs::msg::VehicleStatus>(
        params_.status_topic, QosPreset::kSensor,
        [this](const px4_msgs::msg::VehicleStatus& m, const MessageInfo&) { on_status(m); });
    user_in_ = create_subscription<px4_msgs::msg::TrajectorySetpoint>(
        params_.user_setpoint_topic, QosPreset::kSensor,
        [this](const px4_msgs::msg::TrajectorySetpoint& m, const MessageInfo&) { on_user_setpoint(m); });
    yaw_in_ = create_subscription<swarmsight_msgs::msg::YawCommand>(
        topics::kYawCommand, QosPreset::kCommand,
        [this](const swarmsight_msgs::msg::YawCommand& m, const MessageInfo&) { on_yaw_command(m); });
    if (params_.offboard_heartbeat) create_timer(1.0 / params_.heartbeat_rate_hz, [this] { heartbeat(); });
  }

  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    return {{"odometry_received", odometry_received_},
            {"setpoints_received", user_received_},
            {"setpoints_forwarded", forwarded_},
            {"setpoints_merged", merged_},
            {"vio_resets", vio_resets_},
            {"default_variance_used", default_variance_used_},
            {"offboard", uint64_t{offboard_.load() ? 1u : 0u}}};
  }
  std::string summary() const override {
    return "odometry " + std::to_string(odometry_received_) + ", set-points forwarded " + std::to_string(forwarded_) +
           " (" + std::to_string(merged_) + " with our yaw), VIO resets " + std::to_string(vio_resets_);
  }

 private:
  void on_odometry(const px4_msgs::msg::VehicleOdometry& m) {
    const double t_rx = now();
    px4::Px4Odometry in;
    in.timestamp_us = m.timestamp();
    in.timestamp_sample_us = m.timestamp_sample();
    in.pose_frame = m.pose_frame();
    in.p_N = vec(m.position());
    in.q_NF = Eigen::Quaterniond(m.q()[0], m.q()[1], m.q()[2], m.q()[3]);
    in.velocity_frame = m.velocity_frame();
    in.v = vec(m.velocity());
    in.w_F = vec(m.angular_velocity());
    in.position_variance = vec(m.position_variance());
    in.orientation_variance = vec(m.orientation_variance());
    in.velocity_variance = vec(m.velocity_variance());
    in.reset_counter = m.reset_counter();
    px4::EnuOdometry out;
    const px4::OdometryOutcome o = px4::convert_odometry(in, params_.default_variance, out);
    if (o != px4::OdometryOutcome::kOk) return drop(px4::to_string(o), "PX4 odometry refused");
    if (in.timestamp_us == 0) return drop("no_timestamp", "PX4 odometry without a timestamp");
    if (clock_map_.observe(in.timestamp_us, t_rx))
      drop("clock_jump", "PX4 clock offset changed by more than 1 s (reboot or time sync): re-measured");
    // The estimate's own time when PX4 gives it (timestamp_sample), else the publication's.
    const std::uint64_t sample_us = in.timestamp_sample_us != 0 ? in.timestamp_sample_us : in.timestamp_us;
    const double t = clock_map_.to_ours(sample_us);
    if (have_odom_ && t <= last_t_) return drop("out_of_order", "PX4 odometry not newer than the last");
    if (have_odom_ && in.reset_counter != last_reset_counter_) {
      // uint8 wraps: the number of resets since the last sample.
      const auto n = static_cast<std::uint8_t>(in.reset_counter - last_reset_counter_);
      reset_count_ += n;
      vio_resets_ += n;
      resets_->record(t, reset_count_);
      log()->warn("PX4 estimator reset (reset_counter {} -> {}) at {:.3f} s: the leader re-initialises this drone",
                  last_reset_counter_, in.reset_counter, t);
    }
    last_reset_counter_ = in.reset_counter;
    have_odom_ = true;
    last_t_ = t;
    ++odometry_received_;
    if (out.used_default_variance) ++default_variance_used_;  // PX4 sends NaN for what it does not estimate

    const double yaw_W = yaw_from_quaternion(out.q_WB.w(), out.q_WB.x(), out.q_WB.y(), out.q_WB.z());
    gate_->on_odometry(px4::yaw_enu_to_ned(yaw_W), m.position(), t_rx);

    nav_msgs::msg::Odometry v;
    v.header().stamp(to_msg_time(t));
    v.header().frame_id(drone_ns(drone_id()) + "/odom");
    v.child_frame_id(drone_ns(drone_id()) + "/base_link");
    auto& pose = v.pose().pose();
    pose.position().x(out.p_WB.x());
    pose.position().y(out.p_WB.y());
    pose.position().z(out.p_WB.z());
    pose.orientation().w(out.q_WB.w());
    pose.orientation().x(out.q_WB.x());
    pose.orientation().y(out.q_WB.y());
    pose.orientation().z(out.q_WB.z());
    auto& tw = v.twist().twist();
    tw.linear().x(out.v_B.x());
    tw.linear().y(out.v_B.y());
    tw.linear().z(out.v_B.z());
    tw.angular().x(out.w_B.x());
    tw.angular().y(out.w_B.y());
    tw.angular().z(out.w_B.z());
    v.pose().covariance(out.pose_covariance);
    v.twist().covariance(out.twist_covariance);
    vio_->publish(v);
  }

  void on_status(const px4_msgs::msg::VehicleStatus& m) {
    gate_->on_status(m.nav_state(), now());
    const bool off = gate_->offboard(now());
    if (off != offboard_) log()->info("PX4 {} offboard mode (nav_state {})", off ? "entered" : "left", m.nav_state());
    offboard_ = off;
  }

  void on_yaw_command(const swarmsight_msgs::msg::YawCommand& m) {
    if (m.drone_id() != drone_id()) return drop("wrong_drone", "yaw command for drone " + std::to_string(m.drone_id()));
    if (const char* r =
            gate_->on_yaw_command(m.yaw(), m.max_yaw_rate(), m.task_id(), from_msg_time(m.header().stamp()), now()))
      drop(r, "yaw command of task " + std::to_string(m.task_id()));
  }

  void on_user_setpoint(const px4_msgs::msg::TrajectorySetpoint& m) {
    ++user_received_;  // = forwarded + refused (not_offboard, stale_setpoint)
    std::optional<double> stamp;
    if (m.timestamp() != 0 && clock_map_.valid()) stamp = clock_map_.to_ours(m.timestamp());
    send(gate_->on_user_setpoint(from_msg(m), stamp, now()));
  }

  void heartbeat() {
    const double t = now();
    if (!clock_map_.valid()) return drop("no_odometry", "no PX4 odometry yet: no clock for the heartbeat");
    px4_msgs::msg::OffboardControlMode hb;
    hb.timestamp(clock_map_.to_px4(t));
    hb.position(true);
    offboard_mode_->publish(hb);
    send(gate_->on_hold_tick(t, clock_map_.to_px4(t)));
  }

  void send(const px4::GateOutput& g) {
    if (const char* e = gate_->take_event()) drop(e, "observation yaw expired: the user's yaw is back");
    if (g.refusal) return drop(g.refusal, "set-point not forwarded");
    if (!g.setpoint) return;
    setpoints_->publish(to_msg(*g.setpoint));
    ++forwarded_;
    if (g.merged) ++merged_;
  }

  Px4BridgeParams params_;
  std::unique_ptr<px4::SetpointGate> gate_;
  px4::ClockMap clock_map_;
  std::shared_ptr<VioResetLog> resets_;
  std::shared_ptr<Publisher<nav_msgs::msg::Odometry>> vio_;
  std::shared_ptr<Publisher<px4_msgs::msg::TrajectorySetpoint>> setpoints_;
  std::shared_ptr<Publisher<px4_msgs::msg::OffboardControlMode>> offboard_mode_;
  std::shared_ptr<Subscription<px4_msgs::msg::VehicleOdometry>> odom_in_;
  std::shared_ptr<Subscription<px4_msgs::msg::VehicleStatus>> status_in_;
  std::shared_ptr<Subscription<px4_msgs::msg::TrajectorySetpoint>> user_in_;
  std::shared_ptr<Subscription<swarmsight_msgs::msg::YawCommand>> yaw_in_;
  bool have_odom_ = false;
  double last_t_ = 0.0;
  std::uint8_t last_reset_counter_ = 0;
  std::uint32_t reset_count_ = 0;
  uint64_t odometry_received_ = 0, user_received_ = 0, forwarded_ = 0, merged_ = 0, vio_resets_ = 0,
           default_variance_used_ = 0;
  std::atomic<bool> offboard_{false};
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::Px4Bridge, "px4_bridge")
