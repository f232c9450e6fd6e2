#pragma once
// Ground-truth vehicle: a point mass with speed and acceleration limits and a
// yaw that follows a set-point at a limited rate. Time is passed in.
#include <Eigen/Core>

#include "swarmsight/sim/sim_params.hpp"

namespace swarmsight::sim {

struct DroneTruth {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   ///< [m/s]
  double yaw = 0.0;                                ///< [rad] heading of body x (FLU), (-pi, pi]
  double yaw_rate = 0.0;                           ///< [rad/s] of the last step
  double path_length = 0.0;                        ///< [m] distance travelled so far
};

/// Vehicle limits used by step_vehicle().
struct VehicleLimits {
  double max_speed = 2.0;               ///< [m/s]
  double max_accel = 1.5;               ///< [m/s^2]
  double max_yaw_rate = 1.0471975512;   ///< [rad/s]
  double velocity_time_constant = 0.3;  ///< [s]

  static VehicleLimits from(const FlightParams& f) {
    return {f.max_speed, f.max_accel, f.max_yaw_rate, f.velocity_time_constant};
  }
};

/// Clamps the norm of v to at most `limit`.
Eigen::Vector3d clamp_norm(const Eigen::Vector3d& v, double limit);

/// One step of dt seconds: the velocity moves toward v_cmd_W as a first-order
/// system (time constant tau) with |a| <= max_accel and |v| <= max_speed;
/// the position integrates the new velocity (semi-implicit Euler); the yaw
/// turns toward yaw_setpoint by at most max_yaw_rate * dt the short way round.
/// A non-finite command is treated as "hold the current velocity / yaw".
void step_vehicle(DroneTruth& s, const Eigen::Vector3d& v_cmd_W, double yaw_setpoint, const VehicleLimits& lim,
                  double dt);

}  // namespace swarmsight::sim
