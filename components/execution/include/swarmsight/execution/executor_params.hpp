#pragma once
#include <array>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/common/params.hpp"

namespace swarmsight::execution {

struct ExecutorParams {
  double a_max = 1.0;              ///< [m/s²] braking deceleration the flight controller can do
  double omega = kPi / 3.0;        ///< [rad/s] yaw rate of the set-point ramp
  /// [m] visibility range. The planner judges its 3 m range with up to 1 m of
  /// uncertainty margin; the observer must not reject what it sent.
  double max_range = 4.0;
  double yaw_tolerance = 3.0 * kPi / 180.0;  ///< [rad] "reached the desired yaw"
  double safety_radius = 0.25;               ///< [m] neighbourhood of each trajectory sample that must be known free
  double target_clearance = 0.3;             ///< [m] the visibility ray stops this short of the target
  bool hold_counts_as_blind = true;          ///< add the hold time to t_turn in the safety check
  /// [rad] while the yaw is within this of the flight heading the mapping
  /// camera still sees the path ahead (its FoV half-width minus the angle the
  /// safety neighbourhood subtends at the map's range), so that time does not
  /// count as blind. 0 = every second turned is blind (the paper's t_turn).
  double forward_view_half_angle = 0.0;
  double stationary_speed = 0.1;    ///< [m/s] a trajectory ending slower than this stays in the known map
  double turn_timeout_slack = 1.0;  ///< [s] abort if the yaw is not reached by 2·|Δψ|/ω + this
  std::array<double, 3> camera_offset_B{0.0, 0.0, 0.0};  ///< [m] camera position in body FLU

  template <class V>
  void visit(V& v) {
    v("a_max", a_max, "m/s^2", "braking deceleration for the safety check (paper eq. safe turning)",
      params::positive());
    v("omega", omega, "rad/s", "yaw rate of the turn and return ramps", params::positive());
    v("max_range", max_range, "m", "targets farther than this are not visible", params::positive());
    v("yaw_tolerance", yaw_tolerance, "rad", "the turn has arrived within this of the desired yaw",
      params::open_range(0.0, kPi));
    v("safety_radius", safety_radius, "m",
      "every voxel within this of a trajectory sample must be known free", params::non_negative());
    v("target_clearance", target_clearance, "m",
      "the visibility ray ends this short of the target's estimated position", params::non_negative());
    v("hold_counts_as_blind", hold_counts_as_blind, "bool",
      "count the hold time as time without a forward view in the safety check");
    v("forward_view_half_angle", forward_view_half_angle, "rad",
      "yaw offsets from the flight heading up to this still see the path ahead (not blind); 0 = "
      "every turned second is blind",
      params::range(0.0, kPi));
    v("stationary_speed", stationary_speed, "m/s", "a trajectory ending below this speed never leaves the known map",
      params::non_negative());
    v("turn_timeout_slack", turn_timeout_slack, "s",
      "abort if the desired yaw is not reached by 2*abs(dpsi)/omega + this", params::positive());
    v("camera_offset_B", camera_offset_B, "m", "camera position in the body frame (FLU)");
  }
};

}  // namespace swarmsight::execution
