#pragma once
// Parameters of the px4_bridge component, visible to tools (--list-ports, docs)
// and tests without DDS. The PX4 topic names default to what PX4 v1.16's
// uXRCE-DDS client uses (src/modules/uxrce_dds_client/dds_topics.yaml, with the
// message-version suffix: VehicleStatus is version 1, so vehicle_status_v1;
// PX4 v1.14/v1.15: /fmu/out/vehicle_status). With UXRCE_DDS_NS set on PX4 every
// name gets that namespace in front (/<ns>/fmu/...): set them here or remap.
#include <string>

#include "swarmsight/common/params.hpp"

namespace swarmsight::px4 {

struct Px4BridgeParams {
  std::string odometry_topic = "/fmu/out/vehicle_odometry";
  std::string status_topic = "/fmu/out/vehicle_status_v1";
  std::string setpoint_topic = "/fmu/in/trajectory_setpoint";
  std::string offboard_mode_topic = "/fmu/in/offboard_control_mode";
  /// The user's own planner publishes px4_msgs/TrajectorySetpoint (NED) here.
  std::string user_setpoint_topic = "~/px4/trajectory_setpoint";
  double omega = 1.0471975511965976;  ///< [rad/s] the planner's yaw rate bound (yaw_planner omega)
  double stale_setpoint_s = 0.5;      ///< [s] a user set-point older than this is not forwarded
  double yaw_lifespan_s = 3.0;        ///< [s] a YawCommand older than this is dropped (kCommand lifespan)
  double status_timeout_s = 2.0;      ///< [s] no VehicleStatus for this long = not offboard
  double default_variance = 0.01;     ///< [m², rad², m²/s²] stands in for a NaN variance
  std::string clock = "measured";     ///< measured | synced (PX4 stamps already on our clock)
  double clock_window_s = 10.0;       ///< [s] PX4 clock offset: minimum over this window
  bool offboard_heartbeat = false;    ///< publish OffboardControlMode (position) ourselves
  double heartbeat_rate_hz = 10.0;    ///< [Hz] PX4 wants > 2 Hz
  bool hold = false;                  ///< without user set-points, hold the position (needs offboard_heartbeat)

  template <class V>
  void visit(V& v) {
    v("odometry_topic", odometry_topic, "", "PX4's VehicleOdometry (NED/FRD)");
    v("status_topic", status_topic, "", "PX4's VehicleStatus (v1.16: _v1 suffix; v1.14/1.15: /fmu/out/vehicle_status)");
    v("setpoint_topic", setpoint_topic, "", "PX4's TrajectorySetpoint input");
    v("offboard_mode_topic", offboard_mode_topic, "", "PX4's OffboardControlMode input (offboard_heartbeat)");
    v("user_setpoint_topic", user_setpoint_topic, "", "the user's planner's TrajectorySetpoint (NED)");
    v("omega", omega, "rad/s", "yaw rate bound of a merged observation yaw (the planner's omega)", params::positive());
    v("stale_setpoint_s", stale_setpoint_s, "s", "a user set-point older than this is not forwarded",
      params::positive());
    v("yaw_lifespan_s", yaw_lifespan_s, "s", "a yaw command older than this is dropped", params::positive());
    v("status_timeout_s", status_timeout_s, "s", "no VehicleStatus for this long counts as not offboard",
      params::positive());
    v("default_variance", default_variance, "m^2", "variance used where PX4 sends NaN", params::positive());
    v("clock", clock, "", "measured: PX4 clock offset from arrival times; synced: PX4 stamps are our clock",
      params::one_of({"measured", "synced"}));
    v("clock_window_s", clock_window_s, "s", "window of the PX4 clock offset's minimum", params::positive());
    v("offboard_heartbeat", offboard_heartbeat, "", "send OffboardControlMode heartbeats (position control)");
    v("heartbeat_rate_hz", heartbeat_rate_hz, "Hz", "OffboardControlMode rate", params::range(2.5, 100));
    v("hold", hold, "", "without user set-points hold the position (with offboard_heartbeat)");
  }
  void check(params::Validator& v) const {
    if (hold && !offboard_heartbeat)
      v.fail_rule("hold", "true", "needs offboard_heartbeat: true (PX4 leaves offboard without heartbeats)");
  }
};

}  // namespace swarmsight::px4
