#pragma once
// Shared hand-built world for the executor tests: a known free corridor
// x in [-2, x_end], y in [-3, 3], z in [0, 3] and a drone flying +x at 1 m/s
// at z = 1.5 m.
#include "swarmsight/execution/validity_checks.hpp"
#include "swarmsight/mapping/known_map.hpp"

namespace swarmsight::execution::testing {

inline mapping::KnownMap corridor(double x_end) {
  mapping::KnownMap map;
  map.set_box({-2.0, -3.0, 0.0}, {x_end, 3.0, 3.0}, false);
  return map;
}

inline DroneState flying_state(double t, double speed = 1.0) {
  DroneState s;
  s.p_W = {speed * t, 0.0, 1.5};
  s.v_W = {speed, 0.0, 0.0};
  s.yaw = 0.0;
  s.flight_yaw = 0.0;
  return s;
}

/// Straight line at `speed` from x = speed·t_from for `horizon` seconds, 0.1 s apart.
inline Trajectory straight(double t_from, double horizon, double speed = 1.0) {
  Trajectory tr;
  for (double t = t_from; t <= t_from + horizon + 1e-9; t += 0.1)
    tr.push_back({t, {speed * t, 0.0, 1.5}, {speed, 0.0, 0.0}});
  return tr;
}

}  // namespace swarmsight::execution::testing
