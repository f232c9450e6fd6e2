#pragma once
// Parameters of the local_mapper component's DDS glue, besides KnownMapParams
// (both are read from the component's one flat `params:` map). The depth
// path's range, decimation and drone-box margin are KnownMapParams
// (max_range, pixel_stride, drone_mask_margin).
#include <array>
#include <string>

#include "swarmsight/mapping/known_map.hpp"
#include "swarmsight/common/params.hpp"

namespace swarmsight::mapping {

struct MapperComponentParams {
  double pose_max_age = 0.1;    ///< [s] the odometry sample used as sensor origin must be this close to the cloud
  double pose_history_s = 2.0;  ///< [s] odometry kept for looking up sensor origins
  std::string input = "both";   ///< what is inserted: point clouds, depth images, or both
  bool mask_drones = true;      ///< skip the pixels inside this drone's own detection boxes
  /// [s] how long a depth image waits for this drone's detections of the same
  /// stamp before it is inserted without masks. The detector publishes only
  /// frames with a detection, so absence is only known by waiting. A frame
  /// whose gray image was lost waits the detector's pair_timeout_s (0.2 s)
  /// plus its expiry-timer period (0.05 s) before it is processed depth-only;
  /// on a loaded 2-core host 0.3 s was measured to be too short (late
  /// detections), hence 0.5 s: the map lags the camera by that much.
  double detection_wait_s = 0.5;
  int depth_buffer_frames = 12;  ///< [1] depth images held while waiting (a full buffer inserts the oldest)
  std::array<double, 3> p_BC{0.08, 0.0, 0.02};  ///< [m] camera optical centre in the body frame (FLU), as camera_sim
  std::string save_map_path;    ///< "" = off; else the map is written there as an OctoMap .bt at shutdown
  /// [m] half edge of the box around the drone body (at its newest odometry,
  /// input depth only) whose still-unknown voxels are marked free: the drone is there, so
  /// that space is free, but a forward camera never sees beside or behind its
  /// own drone and the executor's safety check (safety_radius 0.25 m around
  /// the current position, 0.3 m voxels: up to 3 voxels per axis) would
  /// reject every task. 0.5 m covers that neighbourhood. 0 = off.
  double self_free_radius = 0.5;

  template <class V>
  void visit(V& v) {
    v("pose_max_age", pose_max_age, "s",
      "a cloud or depth image is inserted only if odometry is within this of its stamp", params::positive());
    v("pose_history_s", pose_history_s, "s", "odometry history kept for sensor poses", params::positive());
    v("input", input, "", "sensor data inserted into the map", params::one_of({"cloud", "depth", "both"}));
    v("mask_drones", mask_drones, "", "skip depth pixels inside this drone's detection boxes (drones are not obstacles)");
    v("detection_wait_s", detection_wait_s, "s",
      "a depth image waits this long for its detections before it is inserted unmasked", params::range(0.0, 5.0));
    v("depth_buffer_frames", depth_buffer_frames, "1", "depth images held while waiting for detections",
      params::range(1, 100));
    v("p_BC", p_BC, "m", "camera optical centre in the body frame (FLU); R_BC is the forward camera",
      params::range(-1.0, 1.0));
    v("self_free_radius", self_free_radius, "m",
      "depth input: unknown voxels within this (per axis) of the drone body (newest odometry) are marked free (0 = off)",
      params::range(0.0, 2.0));
    v("save_map_path", save_map_path, "", "write the map as an OctoMap .bt file here at shutdown (\"\" = never)");
  }
  bool use_cloud() const { return input != "depth"; }
  bool use_depth() const { return input != "cloud"; }
};

/// All parameters of the component (its one flat `params:` map).
struct LocalMapperParams {
  KnownMapParams map;        ///< the octree and the depth insert
  MapperComponentParams glue;  ///< inputs, sensor poses, masking

  template <class V>
  void visit(V& v) {
    map.visit(v);
    glue.visit(v);
  }
  void check(params::Validator& v) const { map.check(v); }
};

}  // namespace swarmsight::mapping
