#include "swarmsight/perception/depth_rule.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace swarmsight::perception {

DepthRuleResult position_from_box(const cv::Mat& depth_m, const PixelBox& box, const cv::Mat& mask,
                                  const CameraIntrinsics& K, const DepthRuleParams& p) {
  DepthRuleResult r;
  const int x0 = std::max(box.x, 0);
  const int y0 = std::max(box.y, 0);
  const int x1 = std::min(box.x + box.width, depth_m.cols);
  const int y1 = std::min(box.y + box.height, depth_m.rows);
  const bool use_mask = !mask.empty() && mask.rows == box.height && mask.cols == box.width &&
                        mask.type() == CV_8UC1;
  if (x0 >= x1 || y0 >= y1 || depth_m.type() != CV_32FC1) {
    r.error = DepthRuleError::kBoxOutsideImage;
    return r;
  }
  thread_local std::vector<float> values;
  values.clear();
  const float lo = static_cast<float>(p.min_depth);
  const float hi = static_cast<float>(p.max_depth);
  for (int v = y0; v < y1; ++v) {
    const float* d = depth_m.ptr<float>(v);
    const uint8_t* m = use_mask ? mask.ptr<uint8_t>(v - box.y) : nullptr;
    for (int u = x0; u < x1; ++u) {
      if (m && !m[u - box.x]) continue;
      const float z = d[u];
      if (z >= lo && z <= hi) values.push_back(z);  // also rejects NaN
    }
  }
  r.valid_pixels = static_cast<int>(values.size());
  if (r.valid_pixels < p.min_valid_pixels) {
    r.error = DepthRuleError::kNoValidDepth;
    return r;
  }
  const size_t k = std::max<size_t>(1, static_cast<size_t>(std::ceil(p.quantile * values.size())));
  std::nth_element(values.begin(), values.begin() + (k - 1), values.end());
  double sum = 0.0;
  for (size_t i = 0; i < k; ++i) sum += values[i];
  r.surface_depth = sum / static_cast<double>(k);

  // The surface seen is on the ray through the box centre at depth z_s; the
  // centre lies further along the same ray.
  const Eigen::Vector3d ray = K.ray_C(box.centre_u(), box.centre_v());
  const Eigen::Vector3d p_surface = r.surface_depth * ray;
  const double z = r.surface_depth;
  r.p_CT_C = p_surface + (p.surface_to_centre + p.depth_bias_k * z * z) * ray.normalized();
  return r;
}

}  // namespace swarmsight::perception
