#pragma once
// Parameter structs of the world simulator, one per scenario section.
// Each lists its fields once in visit() (units, rule, meaning), which drives
// the YAML loader, the validator and the generated table in docs/simulation.md.
#include <array>
#include <string>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/common/params.hpp"

namespace swarmsight::sim {

/// Section `formation`: the slots the drones hold, in the corridor frame
/// (x forward along the corridor = W x, y to the left, z up).
struct FormationParams {
  std::string shape = "line";  ///< line (abreast, along y) | x (centre + diagonal arms) | grid
  double spacing = 2.0;        ///< [m] neighbour distance in the formation
  int columns = 10;            ///< [1] drones per row, grid only

  template <class V>
  void visit(V& v) {
    v("shape", shape, "", "line: abreast along y; x: drone 0 centre, arms on the diagonals; grid: rows of `columns`",
      params::one_of({"line", "x", "grid"}));
    v("spacing", spacing, "m", "distance between neighbouring slots", params::positive());
    v("columns", columns, "1", "drones per row (grid only)", params::range(1, 10000));
  }
};

/// Section `flight`: reference motion, vehicle limits and controller gains.
struct FlightParams {
  double speed = 1.0;                 ///< [m/s] cruise speed of the formation reference along +x
  double max_speed = 2.0;             ///< [m/s] vehicle speed limit (norm)
  double max_accel = 1.5;             ///< [m/s^2] vehicle acceleration limit (norm)
  double max_yaw_rate = kPi / 3.0;    ///< [rad/s] yaw rate limit (paper: pi/3)
  double altitude = 1.5;              ///< [m] flight height of the formation reference
  double distance = 100.0;            ///< [m] the flight ends when the reference has covered this
  double start_x = -2.0;              ///< [m] x of the formation reference at t = 0
  double position_gain = 1.0;         ///< [1/s] slot tracking gain on the corrected estimate
  double velocity_time_constant = 0.3;  ///< [s] first-order velocity response of the vehicle
  double tree_clearance = 1.0;        ///< [m] surface-to-surface distance at which tree avoidance starts
  double tree_avoid_gain = 1.5;       ///< [1/s] avoidance speed per metre of intrusion into the clearance
  double drone_radius = 0.15;         ///< [m] radius of the vehicle for tree contact
  double safety_radius = 0.5;         ///< [m] drone-drone centre distance below which it counts as a collision

  template <class V>
  void visit(V& v) {
    v("speed", speed, "m/s", "cruise speed of the formation reference along +x", params::positive());
    v("max_speed", max_speed, "m/s", "vehicle speed limit (norm of velocity)", params::positive());
    v("max_accel", max_accel, "m/s^2", "vehicle acceleration limit (norm)", params::positive());
    v("max_yaw_rate", max_yaw_rate, "rad/s", "yaw rate limit when following a yaw set-point (paper: pi/3)",
      params::positive());
    v("altitude", altitude, "m", "flight height of the formation", params::positive());
    v("distance", distance, "m", "the flight ends when the formation reference has covered this distance",
      params::positive());
    v("start_x", start_x, "m", "x of the formation reference at t = 0", params::any());
    v("position_gain", position_gain, "1/s", "slot tracking gain (acts on the corrected position estimate)",
      params::positive());
    v("velocity_time_constant", velocity_time_constant, "s", "first-order velocity response of the vehicle",
      params::positive());
    v("tree_clearance", tree_clearance, "m", "surface-to-surface distance at which tree avoidance starts",
      params::non_negative());
    v("tree_avoid_gain", tree_avoid_gain, "1/s", "avoidance speed per metre of intrusion (0 = no avoidance)",
      params::non_negative());
    v("drone_radius", drone_radius, "m", "vehicle radius for drone-tree contact", params::positive());
    v("safety_radius", safety_radius, "m", "drone-drone distance below which a collision is counted",
      params::positive());
  }
  void check(params::Validator& v) const {
    if (speed > max_speed)
      v.fail_rule("speed", params::detail::to_text(speed), "<= max_speed (" + params::detail::to_text(max_speed) + ")");
  }
};

/// Section `forest`: trees as vertical cylinders in a corridor region
/// x in [x_min, x_min + length], |y| <= width / 2.
struct ForestParams {
  int trees = 75;                ///< [1] total number of trees (authors: ~75 in 100 x 25 m)
  double x_min = 0.0;            ///< [m] start of the forest along x
  double length = 100.0;         ///< [m] extent along x
  double width = 25.0;           ///< [m] extent along y, centred on y = 0
  double radius_min = 0.15;      ///< [m]
  double radius_max = 0.30;      ///< [m]
  double height_min = 4.0;       ///< [m]
  double height_max = 10.0;      ///< [m]
  double lane_half_width = 4.5;  ///< [m] trees keep |y| - radius >= this (the flight lane), except `lane_trees`
  int lane_trees = 0;            ///< [1] trees placed inside the lane on purpose (the controller avoids them)
  double min_gap = 1.0;          ///< [m] minimum surface-to-surface gap between trees

  template <class V>
  void visit(V& v) {
    v("trees", trees, "1", "total number of trees (authors: ~75 in 100 x 25 m)", params::range(0, 100000));
    v("x_min", x_min, "m", "start of the forest along x", params::any());
    v("length", length, "m", "extent of the forest along x", params::positive());
    v("width", width, "m", "extent along y, centred on y = 0", params::positive());
    v("radius_min", radius_min, "m", "smallest trunk radius", params::positive());
    v("radius_max", radius_max, "m", "largest trunk radius", params::positive());
    v("height_min", height_min, "m", "lowest tree", params::positive());
    v("height_max", height_max, "m", "highest tree", params::positive());
    v("lane_half_width", lane_half_width, "m",
      "half width of the flight lane kept free of trunks (0 = no lane)", params::non_negative());
    v("lane_trees", lane_trees, "1", "trees deliberately placed inside the lane (avoided by the controller)",
      params::range(0, 100000));
    v("min_gap", min_gap, "m", "minimum surface-to-surface gap between trunks", params::non_negative());
  }
  void check(params::Validator& v) const {
    if (radius_min > radius_max)
      v.fail_rule("radius_min", params::detail::to_text(radius_min), "<= radius_max");
    if (height_min > height_max)
      v.fail_rule("height_min", params::detail::to_text(height_min), "<= height_max");
    if (lane_trees > trees) v.fail_rule("lane_trees", std::to_string(lane_trees), "<= trees");
    if (lane_half_width + 2.0 * radius_max >= 0.5 * width && trees > lane_trees)
      v.fail_rule("lane_half_width", params::detail::to_text(lane_half_width),
                  "< width / 2 - 2 radius_max (room for trees outside the lane)");
  }
};

/// Section `vio`: the VIO error model. Drift d = p_vio - p_true grows like a
/// real VIO's: a drift *rate* per metre travelled that itself varies slowly
/// (first-order Gauss–Markov in distance, per axis), plus a small random walk.
/// This is deliberately not the filter's own random-walk model.
struct VioParams {
  double rate_hz = 200.0;                                     ///< [Hz] odometry rate
  std::array<double, 3> drift_rate_sigma{0.01, 0.01, 0.005};  ///< [m/m] stationary std of the drift rate
  double drift_rate_correlation_length = 200.0;               ///< [m] Gauss–Markov correlation distance
  std::array<double, 3> random_walk_distance{0.01, 0.01, 0.005};  ///< [m/sqrt(m)]
  std::array<double, 3> random_walk_time{0.0, 0.0, 0.0};         ///< [m/sqrt(s)]
  double yaw_drift_rate_sigma = 0.0;                          ///< [rad/m] std of a constant yaw drift rate
  std::array<double, 3> position_noise{0.0, 0.0, 0.0};       ///< [m] white noise on each sample

  template <class V>
  void visit(V& v) {
    v("rate_hz", rate_hz, "Hz", "VIO odometry rate (real VIO: 100-200 Hz)", params::range(10.0, 1000.0));
    v("drift_rate_sigma", drift_rate_sigma, "m/m",
      "stationary std of the drift rate per metre travelled, per axis (1% = 0.01)", params::non_negative());
    v("drift_rate_correlation_length", drift_rate_correlation_length, "m",
      "distance over which the drift rate decorrelates (Gauss-Markov)", params::positive());
    v("random_walk_distance", random_walk_distance, "m/sqrt(m)", "random-walk drift per sqrt(metre) travelled",
      params::non_negative());
    v("random_walk_time", random_walk_time, "m/sqrt(s)", "random-walk drift per sqrt(second)",
      params::non_negative());
    v("yaw_drift_rate_sigma", yaw_drift_rate_sigma, "rad/m",
      "std of a constant yaw drift rate (0: VIO yaw = true yaw; the filter estimates position drift only)",
      params::non_negative());
    v("position_noise", position_noise, "m", "white noise on each VIO position sample (not accumulated)",
      params::non_negative());
  }
};

/// Section `detection`: what the (simulated) detector can see, for the
/// camera simulator / geometric fast mode that consume the simulator's truth.
struct DetectionParams {
  std::string mode = "geometric";            ///< geometric (fast, from truth) | rendered (camera_sim + detector)
  double sigma = 0.2;                        ///< [m] detection noise std per axis
  double range = 3.0;                        ///< [m] maximum detection range
  double min_range = 0.3;                    ///< [m]
  double fov_horizontal = 80.0 * kPi / 180;  ///< [rad]
  double fov_vertical = 60.0 * kPi / 180;    ///< [rad]
  double rate_hz = 15.0;                     ///< [Hz] camera / detection rate
  bool occlusion = true;                     ///< trees and drones block the line of sight

  template <class V>
  void visit(V& v) {
    v("mode", mode, "", "geometric: detections from truth; rendered: camera images + detector",
      params::one_of({"geometric", "rendered"}));
    v("sigma", sigma, "m", "detection noise std per axis", params::non_negative());
    v("range", range, "m", "maximum detection range", params::positive());
    v("min_range", min_range, "m", "minimum detection range", params::non_negative());
    v("fov_horizontal", fov_horizontal, "rad", "horizontal field of view (80 deg = 1.3963)",
      params::open_range(0.0, 2.0 * kPi));
    v("fov_vertical", fov_vertical, "rad", "vertical field of view (60 deg = 1.0472)", params::open_range(0.0, kPi));
    v("rate_hz", rate_hz, "Hz", "camera and detection rate", params::positive());
    v("occlusion", occlusion, "", "trees and other drones block the line of sight");
  }
  void check(params::Validator& v) const {
    if (min_range >= range) v.fail_rule("min_range", params::detail::to_text(min_range), "< range");
  }
};

/// Section `realism`: what the realistic fidelity (the default; issue 14)
/// charges the method for. Ignored with `fidelity: ideal`. Sources and reasons
/// of every default: docs/simulation.md, "Realistic fidelity".
struct RealismParams {
  // Detector noise (camera frame of the line of sight: depth along it, lateral across it).
  double sigma_depth_at_ref = 0.30;    ///< [m] depth std at reference_range (authors: ~0.3 m at 3 m)
  double sigma_lateral_at_ref = 0.10;  ///< [m] lateral std at reference_range
  double reference_range = 3.0;        ///< [m] range of the two sigmas above
  double sigma_min = 0.03;             ///< [m] floor of both stds at short range
  double noise_time_constant = 0.5;    ///< [s] AR(1) correlation time of the noise of one observer-target pair
  double surface_bias_fraction = 0.67;  ///< [1] detection pulled toward the camera by this share of the target's
                                        ///< radius along the line of sight (mean depth of a sphere's visible side)
  std::array<double, 3> target_semi_axes{0.15, 0.15, 0.05};  ///< [m] drone ellipsoid, body x, y, z
  // Misses and false positives.
  double miss_probability = 0.05;      ///< [1] random miss per detectable target and frame
  double edge_margin = 0.02;           ///< [rad] a silhouette closer than this to the image edge is missed
  double false_positive_rate = 0.01;   ///< [1] per visible trunk and frame: a trunk detected as a drone
  double drone_occlusion_radius = 0.15;  ///< [m] another drone within this of the line of sight hides the target
  // Latency: image time -> detection at the leader.
  double delay_mean = 0.08;            ///< [s] mean latency (stamped at the image time)
  double delay_jitter = 0.03;          ///< [s] std of the latency (truncated at 0)
  // VIO and map.
  double vio_turn_drift = 0.01;        ///< [m/rad] extra VIO drift per radian of yaw turned
  double map_rate_hz = 2.0;            ///< [Hz] each drone inserts what its camera sees into its own known map
  double map_range = 5.0;              ///< [m] depth range of that camera (camera_sim max_depth)
  double map_self_free_radius = 0.5;   ///< [m] the unseen box around the drone's own body marked free

  template <class V>
  void visit(V& v) {
    v("sigma_depth_at_ref", sigma_depth_at_ref, "m",
      "detection depth std at reference_range, growing with range^2 (authors: ~0.3 m at 3 m)", params::non_negative());
    v("sigma_lateral_at_ref", sigma_lateral_at_ref, "m",
      "detection std across the line of sight at reference_range, growing with range", params::non_negative());
    v("reference_range", reference_range, "m", "range at which the two stds above hold", params::positive());
    v("sigma_min", sigma_min, "m", "floor of the detection stds at short range", params::non_negative());
    v("noise_time_constant", noise_time_constant, "s",
      "AR(1) correlation time of one observer-target pair's detection noise (0 = white)", params::non_negative());
    v("surface_bias_fraction", surface_bias_fraction, "1",
      "bias toward the camera as a share of the target's radius along the viewing direction", params::range(0.0, 1.0));
    v("target_semi_axes", target_semi_axes, "m", "the drone as an ellipsoid (body x, y, z)", params::positive());
    v("miss_probability", miss_probability, "1", "random miss per detectable target and frame",
      params::range(0.0, 1.0));
    v("edge_margin", edge_margin, "rad", "silhouettes closer than this to the image edge are missed",
      params::non_negative());
    v("false_positive_rate", false_positive_rate, "1", "probability per visible trunk and frame of a false detection",
      params::range(0.0, 1.0));
    v("drone_occlusion_radius", drone_occlusion_radius, "m",
      "another drone within this distance of the line of sight hides the target (0 = never)", params::non_negative());
    v("delay_mean", delay_mean, "s", "mean image-to-leader latency of a detection frame", params::non_negative());
    v("delay_jitter", delay_jitter, "s", "std of that latency (truncated at 0)", params::non_negative());
    v("vio_turn_drift", vio_turn_drift, "m/rad", "extra VIO drift per radian of yaw turned", params::non_negative());
    v("map_rate_hz", map_rate_hz, "Hz", "rate at which each drone inserts its camera's view into its known map",
      params::positive());
    v("map_range", map_range, "m", "depth range of the mapping camera (camera_sim max_depth)", params::positive());
    v("map_self_free_radius", map_self_free_radius, "m",
      "half size of the box around the drone's body marked free if unknown (local_mapper self_free_radius)",
      params::non_negative());
  }
};

/// The scalar top-level keys of a scenario file.
struct ScenarioHeader {
  std::string name = "unnamed";
  std::string description;
  int drones = 4;                ///< [1]
  std::int64_t seed = 1;         ///< scenario seed: forest and every drone's VIO drift derive from it
  double duration_s = 0.0;       ///< [s] 0 = until the reference has covered flight.distance
  double metrics_rate_hz = 10.0; ///< [Hz] rate at which metrics are sampled
  std::vector<std::string> modes{"vio", "passive", "active"};
  /// realistic: the detector, map and VIO costs of section `realism` (issue 14);
  /// ideal: the earlier model (true ids, white sigma noise, true-trunk map, no
  /// delay, no turning cost), kept so earlier numbers can be reproduced.
  std::string fidelity = "realistic";

  bool ideal() const { return fidelity == "ideal"; }

  template <class V>
  void visit(V& v) {
    v("name", name, "", "scenario name (report.json `scenario`)");
    v("description", description, "", "free text");
    v("drones", drones, "1", "number of drones", params::range(1, 10000));
    v("seed", seed, "1", "seed of the forest and of every drone's VIO drift", params::non_negative());
    v("duration_s", duration_s, "s", "flight duration limit (0 = until flight.distance is covered)",
      params::non_negative());
    v("metrics_rate_hz", metrics_rate_hz, "Hz", "rate at which metrics are sampled", params::positive());
    v("modes", modes, "", "modes to fly with the same seed", params::one_of({"vio", "passive", "active", "omni"}));
    v("fidelity", fidelity, "",
      "realistic: section `realism` applies (docs/simulation.md); ideal: true ids, white noise, true map",
      params::one_of({"realistic", "ideal"}));
  }
  void check(params::Validator& v) const {
    if (modes.empty()) v.fail_rule("modes", "[]", "at least one mode");
  }
};

}  // namespace swarmsight::sim
