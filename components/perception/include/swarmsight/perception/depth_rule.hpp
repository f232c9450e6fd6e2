#pragma once
// Position of a drone from its bounding box (paper, Sec. V "Detection"):
// depth = mean of the q = 25% smallest valid depths inside the box (this
// ignores background pixels), plus a surface-to-centre offset along the ray;
// bearing = the ray through the box centre.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/camera_model.hpp"
#include "swarmsight/perception/detection.hpp"

namespace swarmsight::perception {

struct DepthRuleParams {
  double min_depth = 0.3;          ///< [m] smaller depths are invalid
  double max_depth = 5.0;          ///< [m] larger depths are invalid
  double quantile = 0.25;          ///< fraction of the smallest valid depths averaged
  double surface_to_centre = 0.138;  ///< [m] added along the ray: surface -> body centre (calibrated)
  double depth_bias_k = 0.0085;    ///< [1/m] also added along the ray: k z^2 (quantile selection bias, calibrated)
  int min_valid_pixels = 4;        ///< fewer valid depths in the box: no position

  template <class V>
  void visit(V& v) {
    v("min_depth", min_depth, "m", "smallest valid depth", params::positive());
    v("max_depth", max_depth, "m", "largest valid depth", params::positive());
    v("quantile", quantile, "1", "fraction of the smallest valid depths averaged (paper: 0.25)",
      params::range(0.01, 1.0));
    v("surface_to_centre", surface_to_centre, "m", "offset along the ray from the seen surface to the drone centre",
      params::range(0.0, 1.0));
    v("depth_bias_k", depth_bias_k, "1/m",
      "extra offset k z^2 along the ray compensating the quantile's pull towards near noise", params::range(-1.0, 1.0));
    v("min_valid_pixels", min_valid_pixels, "px", "minimum valid depths inside a box", params::range(1, 1000000));
  }
  void check(params::Validator& v) const {
    if (!(min_depth < max_depth))
      v.fail_rule("max_depth", std::to_string(max_depth), "> min_depth (" + std::to_string(min_depth) + ")");
  }
};

enum class DepthRuleError { kOk, kBoxOutsideImage, kNoValidDepth };

struct DepthRuleResult {
  DepthRuleError error = DepthRuleError::kOk;
  double surface_depth = 0.0;             ///< [m] mean of the smallest-quantile depths
  int valid_pixels = 0;
  Eigen::Vector3d p_CT_C = Eigen::Vector3d::Zero();  ///< [m] drone centre in C
  bool ok() const { return error == DepthRuleError::kOk; }
};

/// depth_m: CV_32FC1 metres. mask: empty or CV_8UC1 of the box's size. The box
/// is clipped to the image; nothing outside is read.
DepthRuleResult position_from_box(const cv::Mat& depth_m, const PixelBox& box, const cv::Mat& mask,
                                  const CameraIntrinsics& K, const DepthRuleParams& p);

}  // namespace swarmsight::perception
