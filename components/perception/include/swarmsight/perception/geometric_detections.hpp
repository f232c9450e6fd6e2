#pragma once
// Fast mode: detections straight from geometry, without rendering (for large
// swarms). A target is detected when
//  * its centre depth is in [min_depth, max_depth] and its projected
//    silhouette lies inside the image (border margin as the classical
//    detector, which drops cut silhouettes),
//  * at least min_visible_fraction of 9 sample points spread over its
//    silhouette are visible: the segment camera -> point hits no tree
//    cylinder and no other drone,
// and the measurement is drawn from the detector's DetectionNoiseModel, whose
// defaults were measured on the image pipeline (docs/perception.md), so both
// modes have the same noise statistics (tested in geometric_detections_test).
#include <random>
#include <vector>

#include <Eigen/Core>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/camera_model.hpp"
#include "swarmsight/perception/detection.hpp"
#include "swarmsight/perception/scene.hpp"

namespace swarmsight::perception {

struct GeometricDetectionParams {
  double min_depth = 0.3;  ///< [m] target centre depth
  double max_depth = 4.6;  ///< [m] classical detector: components up to 4.5 m (surface) are kept
  int border_margin_px = 1;
  double min_visible_fraction = 0.5;
  bool report_ids = false;  ///< true: detections carry the true target id
  DetectionNoiseModel noise;

  template <class V>
  void visit(V& v) {
    v("min_depth", min_depth, "m", "smallest detected centre depth", params::positive());
    v("max_depth", max_depth, "m", "largest detected centre depth", params::positive());
    v("border_margin_px", border_margin_px, "px", "silhouette must stay this far inside the image", params::range(0, 100));
    v("min_visible_fraction", min_visible_fraction, "1", "share of silhouette samples that must be unoccluded",
      params::range(0.0, 1.0));
    v("report_ids", report_ids, "", "attach the true target id (else anonymous like the image detector)");
    noise.visit(v);
  }
  void check(params::Validator& v) const {
    if (!(min_depth < max_depth))
      v.fail_rule("max_depth", std::to_string(max_depth), "> min_depth (" + std::to_string(min_depth) + ")");
  }
};

/// Visible fraction (0..1) of target drone `target`'s silhouette samples seen
/// from camera position p_WC; trees and drones other than the target and the
/// observer occlude.
double visible_fraction(const Scene& scene, int observer_id, const DroneShape& target, const Eigen::Vector3d& p_WC);

/// Detections of every drone except observer_id, as the detector on drone
/// observer_id at true pose (p_WB, R_WB) would report them. Each detection's
/// target_id is the true id when report_ids, else kAnonymousTarget; `truth_ids`
/// (optional) receives the true id of each detection in order.
std::vector<Detection> geometric_detections(const Scene& scene, int observer_id, const Eigen::Vector3d& p_WB,
                                            const Eigen::Matrix3d& R_WB, const CameraIntrinsics& K,
                                            const CameraMount& mount, const GeometricDetectionParams& p,
                                            std::mt19937_64& rng, std::vector<int>* truth_ids = nullptr);

}  // namespace swarmsight::perception
