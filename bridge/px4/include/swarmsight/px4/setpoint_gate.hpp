#pragma once
// The set-point path of px4_bridge (pure): the user's TrajectorySetpoint in,
// swarmsight's yaw merged in during an observation, PX4's offboard mode and
// the ages of both inputs checked before anything goes out.
//
// * Outside an observation a user set-point passes bit for bit.
// * During one (a YawCommand with task_id != 0, not older than its lifespan)
//   the set-point keeps the user's position, velocity, acceleration and jerk,
//   and its yaw moves toward the commanded one at most ω per second
//   (ω = min(the command's max_yaw_rate, the planner's omega)): PX4's own yaw
//   rate limit (MPC_YAWRAUTO_MAX) may be larger than what the planner assumed
//   when it decided the observation was safe. yawspeed is the feed-forward of
//   that slew, 0 once the yaw is reached. Yaw in NED: ψ_N = π/2 − ψ_W.
// * Refused, each with its reason (the component counts it with drop()):
//   not_offboard (VehicleStatus says PX4 is not in offboard mode, or none came
//   yet, or the last is older than status_timeout_s), stale_setpoint (the
//   user's set-point is older than stale_setpoint_s: by its own PX4 stamp when
//   it has one, by its arrival otherwise), invalid_yaw_command (NaN/Inf),
//   stale_yaw_command (older than its lifespan on arrival); an observation
//   whose command outlives its lifespan ends (yaw_command_expired) and the
//   user's yaw returns.
// * hold (optional, for a drone that hovers under swarmsight alone): without a
//   fresh user set-point the gate makes one, holding the position PX4 reported
//   when the user's stream was last missing, with the merged yaw.
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

namespace swarmsight::px4 {

/// px4_msgs/TrajectorySetpoint (NED; NaN = not controlled).
struct Setpoint {
  std::uint64_t timestamp_us = 0;
  std::array<float, 3> position{NAN, NAN, NAN};
  std::array<float, 3> velocity{NAN, NAN, NAN};
  std::array<float, 3> acceleration{NAN, NAN, NAN};
  std::array<float, 3> jerk{NAN, NAN, NAN};
  float yaw = NAN;
  float yawspeed = NAN;
};

struct SetpointGateParams {
  double omega = 1.0471975511965976;     ///< [rad/s] the planner's yaw rate bound
  double stale_setpoint_s = 0.5;         ///< [s]
  double yaw_lifespan_s = 3.0;           ///< [s] a YawCommand's lifespan (QoS kCommand)
  double status_timeout_s = 2.0;         ///< [s] VehicleStatus comes at 5 Hz (dds_topics.yaml rate_limit)
  std::uint8_t offboard_nav_state = 14;  ///< VehicleStatus NAVIGATION_STATE_OFFBOARD
  bool hold = false;
};

struct GateOutput {
  std::optional<Setpoint> setpoint;  ///< what goes to /fmu/in/trajectory_setpoint
  const char* refusal = nullptr;     ///< drop reason when nothing goes out
  bool merged = false;               ///< the yaw is swarmsight's
};

class SetpointGate {
 public:
  explicit SetpointGate(const SetpointGateParams& p) : p_(p) {}

  void on_status(std::uint8_t nav_state, double now);
  /// The drone's current yaw (NED) and position (NED), from its odometry: where
  /// the yaw slew starts and what hold keeps.
  void on_odometry(double yaw_N, const std::array<float, 3>& p_N, double now);
  /// A YawCommand: yaw in W (ENU) [rad], max rate [rad/s], task (0 = back to
  /// the flight heading), stamp (our clock) [s]. Returns a refusal or nullptr.
  const char* on_yaw_command(double yaw_W, double max_yaw_rate, std::uint64_t task_id, double stamp, double now);
  /// A user set-point arriving at `now`; `stamp_ours` its PX4 stamp mapped to
  /// our clock (nullopt when it has none). Decides what to forward.
  GateOutput on_user_setpoint(const Setpoint& sp, std::optional<double> stamp_ours, double now);
  /// The hold timer: a set-point of its own when hold is on and the user's is
  /// missing or stale; `px4_now_us` stamps it.
  GateOutput on_hold_tick(double now, std::uint64_t px4_now_us);

  bool offboard(double now) const;
  bool observing(double now) const;
  /// Reason of the last observation end, once (nullptr otherwise).
  const char* take_event();

 private:
  Setpoint merge(Setpoint sp, double now);

  SetpointGateParams p_;
  std::optional<std::uint8_t> nav_state_;
  double status_rx_ = -1e300;
  std::optional<double> yaw_N_now_;
  std::optional<std::array<float, 3>> p_N_now_;
  // The observation.
  bool cmd_active_ = false;
  double cmd_yaw_N_ = 0.0;
  double cmd_rate_ = 0.0;
  double cmd_stamp_ = 0.0;
  std::optional<double> slew_yaw_N_;  ///< the yaw last sent during this observation
  double slew_t_ = 0.0;
  // The user's stream.
  double user_rx_ = -1e300;
  std::optional<std::array<float, 3>> hold_p_N_;
  const char* event_ = nullptr;
};

}  // namespace swarmsight::px4
