#pragma once
// Classical (no learned weights) drone box backend on the depth image.
//
// 1. A 3x3 median filter reduces stereo noise (segmentation only; the depth
//    rule later reads the raw depth).
// 2. Depth discontinuities: between 4-neighbours whose depths differ by more
//    than tau(z) = edge_rel z + edge_sigmas sqrt(2) noise_k z^2, the farther
//    pixel is cut, so a near object keeps its full silhouette.
// 3. Connected components (4-connectivity) of valid, uncut pixels.
// 4. Size priors from the drone's physical size at the component's depth:
//    metric width w z / fx and height h z / fy within bounds around the
//    0.3 m x 0.1 m body (a tree trunk is far too tall, ground patches too
//    deep), enough fill of the box, a small depth spread, and (by default) not
//    touching the image border, because a cut silhouette biases the bearing.
// 5. No vertical continuation: a trunk piece cut out by noise continues just
//    above or below its box at the same depth; a flying drone does not.
// The gray image is not needed by this backend.
#include <string>
#include <vector>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/box_detector.hpp"

namespace swarmsight::perception {

struct ClassicalDetectorParams {
  // Valid depth range: not a key of its own, DroneDetectorConfig copies the
  // depth rule's min_depth / max_depth (one sensor, one range).
  double min_depth = 0.3;  ///< [m]
  double max_depth = 5.0;  ///< [m]
  bool median_prefilter = true;
  double edge_rel = 0.06;       ///< [1] discontinuity threshold, relative part
  double edge_sigmas = 4.0;     ///< [1] discontinuity threshold in noise stds
  double noise_k = 0.009;       ///< [1/m] depth noise std k z^2 after the prefilter (patch-correlated part survives it)
  double max_detection_depth = 4.5;  ///< [m] farther components are dropped (noise near max_depth fragments trunks)
  double max_continuation = 0.3;     ///< [1] share of the rows just above + below the box at the same depth
  double min_metric_width = 0.10;   ///< [m]
  double max_metric_width = 0.45;   ///< [m]
  double min_metric_height = 0.04;  ///< [m]
  double max_metric_height = 0.40;  ///< [m]
  double min_fill = 0.4;            ///< [1] component area / box area
  double max_depth_std = 0.12;      ///< [m] plus 2 noise stds
  int min_area_px = 12;             ///< [px]
  bool reject_border = true;        ///< drop components touching the image border
  int border_margin_px = 1;         ///< [px]

  template <class V>
  void visit(V& v) {
    v("classical_median_prefilter", median_prefilter, "", "3x3 median on depth before segmentation");
    v("classical_edge_rel", edge_rel, "1", "depth discontinuity threshold, part relative to depth", params::non_negative());
    v("classical_edge_sigmas", edge_sigmas, "1", "depth discontinuity threshold, in noise stds", params::non_negative());
    v("classical_noise_k", noise_k, "1/m", "per-pixel depth noise std k z^2 seen by the segmentation", params::non_negative());
    v("classical_max_detection_depth", max_detection_depth, "m", "components farther away are dropped", params::positive());
    v("classical_max_continuation", max_continuation, "1",
      "drop a component when this share of the rows just above and below it continues at its depth (trunk pieces)",
      params::range(0.0, 1.0));
    v("classical_min_metric_width", min_metric_width, "m", "narrowest accepted component", params::non_negative());
    v("classical_max_metric_width", max_metric_width, "m", "widest accepted component", params::positive());
    v("classical_min_metric_height", min_metric_height, "m", "lowest accepted component", params::non_negative());
    v("classical_max_metric_height", max_metric_height, "m", "tallest accepted component (rejects trunks)", params::positive());
    v("classical_min_fill", min_fill, "1", "minimum component area / box area", params::range(0.0, 1.0));
    v("classical_max_depth_std", max_depth_std, "m", "maximum depth spread inside a component (plus 2 noise stds)",
      params::positive());
    v("classical_min_area_px", min_area_px, "px", "smallest component", params::range(1, 1000000));
    v("classical_reject_border", reject_border, "", "drop components touching the image border (cut silhouettes)");
    v("classical_border_margin_px", border_margin_px, "px", "border width for reject_border", params::range(0, 100));
  }
  void check(params::Validator& v) const {
    if (!(min_metric_width < max_metric_width))
      v.fail_rule("classical_max_metric_width", std::to_string(max_metric_width), "> classical_min_metric_width");
    if (!(min_metric_height < max_metric_height))
      v.fail_rule("classical_max_metric_height", std::to_string(max_metric_height), "> classical_min_metric_height");
  }
};

class ClassicalBoxDetector final : public BoxDetector {
 public:
  explicit ClassicalBoxDetector(const ClassicalDetectorParams& p = {}) : p_(p) {}
  std::vector<BoxCandidate> detect(const cv::Mat& depth_m, const cv::Mat& gray, const CameraIntrinsics& K) override;
  std::string name() const override { return "classical"; }
  bool uses_gray() const override { return false; }

 private:
  ClassicalDetectorParams p_;
  // Buffers reused between frames (one detector per camera, one thread).
  struct ComponentStats {
    int u0 = 1 << 30, u1 = -1, v0 = 1 << 30, v1 = -1, area = 0;
  };
  cv::Mat filtered_, binary_, labels_;
  std::vector<ComponentStats> stats_;
};

}  // namespace swarmsight::perception
