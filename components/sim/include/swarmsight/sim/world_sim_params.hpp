#pragma once
// Parameters of the world_sim component (the simulator container's world:
// clock, VIO, ground truth, geometric detections, paths, obstacle clouds).
#include <cstdint>
#include <string>

#include "swarmsight/common/params.hpp"

namespace swarmsight::sim {

struct WorldSimParams {
  std::string scenario;             ///< scenario YAML path (required)
  std::int64_t seed = -1;           ///< [1] override of the scenario seed (-1 = the scenario's)
  double duration_s = 0.0;          ///< [s] override of duration_s (0 = the scenario's)
  double distance = 0.0;            ///< [m] override of flight.distance (0 = the scenario's)
  std::string mode = "active";      ///< vio | passive | active | omni (passive with an omnidirectional camera)
  std::string fidelity;             ///< override of the scenario's fidelity ("" = the scenario's; realistic | ideal)
  std::string detections = "geometric";  ///< geometric: produced here | rendered: camera_sim + drone_detector
  double speed = 4.0;               ///< [1] sim time per wall time
  std::string result;               ///< where the mode's report JSON goes ("" = nowhere)
  double step_period_s = 0.005;     ///< [s] wall period of the stepping timer
  double max_step_s = 0.05;         ///< [s] sim time advanced per timer callback at most (CPU-bound runs fall behind)
  double start_timeout_s = 60.0;    ///< [s] wall time to wait for the swarm to be operational
  bool wait_for_swarm = true;       ///< false: fly once the per-drone readers match (drones that are not swarmsight containers)
  double progress_period_s = 10.0;  ///< [s] sim time between progress lines (0 = none)
  double ground_truth_rate_hz = 30.0;
  double path_rate_hz = 5.0;
  double path_horizon_s = 10.0;
  double path_dt_s = 0.2;
  double obstacle_rate_hz = 5.0;
  int obstacle_rays_h = 41;
  int obstacle_rays_v = 9;
  double obstacle_fov_v = 0.28;     ///< [rad] vertical spread of the obstacle rays (±8°)
  double obstacle_range = 8.0;      ///< [m] = local_mapper max_range
  double drain_s = 1.5;             ///< [s] sim time the clock runs on after the flight
  /// [s] sim time the drain may run on, past drain_s, until the leader's
  /// drift_estimator and yaw_planner have sent a status stamped after it: the
  /// report's tallies (detections used, task time-outs) come from
  /// /swarm/status, which a container with status_heartbeat_s sends
  /// only on news or once per heartbeat.
  double tally_wait_s = 10.0;
  /// nav_msgs: VIO on /drone_<i>/vio/odometry; px4: as a simulated PX4 on
  /// /drone_<i>/fmu/out/vehicle_odometry (+ vehicle_status_v1, offboard) for px4_bridge.
  std::string vio_output = "nav_msgs";
  /// Realistic geometric frames: score the leader's associations
  /// (/swarm/associations, drift_estimator publish_associations) against the
  /// truth of each frame sent, as simulate does in process.
  bool score_associations = false;

  template <class V>
  void visit(V& v) {
    v("scenario", scenario, "", "scenario YAML file");
    v("seed", seed, "1", "override of the scenario seed (-1: keep)", params::range(-1, 9.0e15));
    v("duration_s", duration_s, "s", "override of duration_s (0: keep)", params::non_negative());
    v("distance", distance, "m", "override of flight.distance (0: keep)", params::non_negative());
    v("mode", mode, "", "which flight (omni: passive with every pair in range seen whatever the yaw)",
      params::one_of({"vio", "passive", "active", "omni"}));
    v("fidelity", fidelity, "", "override of the scenario's fidelity (empty: keep)",
      params::one_of({"", "realistic", "ideal"}));
    v("detections", detections, "", "who produces /swarm/detections", params::one_of({"geometric", "rendered"}));
    v("speed", speed, "1", "sim seconds per wall second", params::range(0.01, 1000));
    v("result", result, "", "path of the mode report JSON written at the end");
    v("step_period_s", step_period_s, "s", "wall period of the stepping timer", params::range(0.0005, 1));
    v("max_step_s", max_step_s, "s", "sim time advanced per callback at most", params::range(0.001, 10));
    v("start_timeout_s", start_timeout_s, "s", "wall time to wait for the swarm to be operational",
      params::positive());
    v("wait_for_swarm", wait_for_swarm, "",
      "true: fly once leader, filter and task topics are up (from /swarm/status); false: once the readers match");
    v("progress_period_s", progress_period_s, "s", "sim time between progress lines (0 = none)",
      params::non_negative());
    v("ground_truth_rate_hz", ground_truth_rate_hz, "Hz", "true poses on /sim/ground_truth", params::range(1, 1000));
    v("path_rate_hz", path_rate_hz, "Hz", "planned paths (active mode)", params::range(0.1, 100));
    v("path_horizon_s", path_horizon_s, "s", "planned path horizon", params::range(0.5, 60));
    v("path_dt_s", path_dt_s, "s", "planned path sample spacing", params::range(0.01, 5));
    v("obstacle_rate_hz", obstacle_rate_hz, "Hz", "obstacle clouds (active mode)", params::range(0.1, 100));
    v("obstacle_rays_h", obstacle_rays_h, "1", "obstacle rays across the horizontal FoV", params::range(2, 2000));
    v("obstacle_rays_v", obstacle_rays_v, "1", "obstacle ray rows", params::range(1, 200));
    v("obstacle_fov_v", obstacle_fov_v, "rad", "vertical spread of the obstacle rays", params::range(0, 3.1));
    v("obstacle_range", obstacle_range, "m", "obstacle hits beyond this are free rays (= mapper max_range)",
      params::positive());
    v("drain_s", drain_s, "s", "sim time the clock runs on after the flight", params::range(0, 60));
    v("tally_wait_s", tally_wait_s, "s",
      "sim time the drain may run on for statuses with the final tallies (0: do not wait)", params::range(0, 600));
    v("vio_output", vio_output, "", "nav_msgs: ~/vio/odometry; px4: PX4's VehicleOdometry + VehicleStatus per drone",
      params::one_of({"nav_msgs", "px4"}));
    v("score_associations", score_associations, "",
      "score the leader's associations (/swarm/associations) against the truth of the realistic frames sent");
  }
};

}  // namespace swarmsight::sim
