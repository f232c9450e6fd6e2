#pragma once
// Parameters of the observation_executor component's DDS glue, besides
// ExecutorParams (both are read from the component's one flat `params:` map).
#include "swarmsight/execution/executor_params.hpp"
#include "swarmsight/common/params.hpp"

namespace swarmsight::execution {

struct ExecutorComponentParams {
  double tick_hz = 20.0;           ///< [Hz] control rate
  double path_max_age = 0.5;       ///< [s] a planned path whose header stamp is older is ignored
  double fallback_horizon = 5.0;   ///< [s] constant-velocity trajectory length without a path
  double fallback_dt = 0.1;        ///< [s] its sample spacing
  double heading_min_speed = 0.3;  ///< [m/s] above this the flight heading is the velocity's heading
  double odometry_max_age = 0.5;   ///< [s] no tick on older odometry

  template <class V>
  void visit(V& v) {
    v("tick_hz", tick_hz, "Hz", "control rate of the executor (yaw commands)", params::range(1, 1000));
    v("path_max_age", path_max_age, "s", "a planned path whose header stamp is older than this is ignored",
      params::positive());
    v("fallback_horizon", fallback_horizon, "s", "constant-velocity trajectory length when no path is fresh",
      params::positive());
    v("fallback_dt", fallback_dt, "s", "sample spacing of the constant-velocity trajectory", params::positive());
    v("heading_min_speed", heading_min_speed, "m/s",
      "above this speed the flight heading is the velocity's heading, else the yaw when last idle",
      params::non_negative());
    v("odometry_max_age", odometry_max_age, "s", "no tick (no command) on odometry older than this",
      params::positive());
  }
};

/// All parameters of the component (its one flat `params:` map).
struct ObservationExecutorParams {
  ExecutorParams executor;       ///< the state machine and checks
  ExecutorComponentParams glue;  ///< rates, path and odometry ages

  template <class V>
  void visit(V& v) {
    executor.visit(v);
    glue.visit(v);
  }
};

}  // namespace swarmsight::execution
