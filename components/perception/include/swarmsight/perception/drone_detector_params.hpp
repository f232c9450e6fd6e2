#pragma once
// Parameters of the drone_detector DDS component: the whole detector
// configuration (DroneDetectorConfig: backend, depth rule, noise model,
// classical_*, yolo_*, association) plus what only the component needs (the
// camera mount and the depth/gray pairing). One flat YAML map, one visit(),
// so an unknown key is an error like everywhere else.
#include <array>
#include <string>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/camera_model.hpp"
#include "swarmsight/perception/drone_detector_config.hpp"

namespace swarmsight::perception {

struct DroneDetectorComponentParams {
  DroneDetectorConfig detector;
  /// Must equal the camera's mount (camera_sim's `p_BC` in simulation):
  /// CameraInfo carries no extrinsics and there is no TF here.
  std::array<double, 3> p_BC{0.08, 0.0, 0.02};  ///< [m]
  double pair_timeout_s = 0.2;  ///< [s] 3 frames at 15 Hz
  int pair_buffer_frames = 5;   ///< [1]
  /// [s] no depth image for this long = the camera stopped (reported once as
  /// drop.camera_stalled, gauge camera_stalled); 0 = never.
  double camera_timeout_s = 1.0;
  /// none: anonymous detections; states: ids from the shared states on
  /// /swarm/states (association prior, associate_detections).
  std::string association_prior = "none";
  double association_sigma = 0.5;    ///< [m] per-axis std of a predicted relative position (relative VIO drift)
  double association_max_age = 0.5;  ///< [s] states farther than this from the image stamp are not used

  template <class V>
  void visit(V& v) {
    detector.visit(v);
    v("p_BC", p_BC, "m", "camera optical centre in the body frame (FLU); R_BC is the forward camera",
      params::range(-1.0, 1.0));
    v("pair_timeout_s", pair_timeout_s, "s",
      "how long a depth (gray) image waits for the gray (depth) image with the same stamp", params::range(0.001, 10.0));
    v("pair_buffer_frames", pair_buffer_frames, "1", "images per stream kept while waiting for their partner",
      params::range(1, 100));
    v("camera_timeout_s", camera_timeout_s, "s",
      "no depth image for this long is reported as a stalled camera (0: never)", params::range(0.0, 3600.0));
    v("association_prior", association_prior, "", "where target ids come from (none = anonymous)",
      params::one_of({"none", "states"}));
    v("association_sigma", association_sigma, "m", "per-axis std of a predicted relative position",
      params::positive());
    v("association_max_age", association_max_age, "s", "shared states this far from the image stamp are not used",
      params::positive());
  }
  void check(params::Validator& v) const { detector.check(v); }

  CameraMount mount() const {
    CameraMount m;
    m.p_BC = Eigen::Vector3d(p_BC[0], p_BC[1], p_BC[2]);
    return m;
  }
};

}  // namespace swarmsight::perception
