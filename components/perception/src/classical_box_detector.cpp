#include "swarmsight/perception/classical_box_detector.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace swarmsight::perception {

std::vector<BoxCandidate> ClassicalBoxDetector::detect(const cv::Mat& depth_m, const cv::Mat& /*gray*/,
                                                       const CameraIntrinsics& K) {
  std::vector<BoxCandidate> out;
  if (depth_m.empty() || depth_m.type() != CV_32FC1) return out;
  const int W = depth_m.cols;
  const int H = depth_m.rows;
  if (p_.median_prefilter) {
    cv::medianBlur(depth_m, filtered_, 3);
  } else {
    depth_m.copyTo(filtered_);
  }
  const float lo = static_cast<float>(p_.min_depth);
  const float hi = static_cast<float>(p_.max_depth);
  const float rel = static_cast<float>(p_.edge_rel);
  const float kn = static_cast<float>(p_.edge_sigmas * std::sqrt(2.0) * p_.noise_k);

  // Valid pixels (NaN fails both comparisons).
  cv::inRange(filtered_, cv::Scalar(lo), cv::Scalar(hi), binary_);
  // Cut the farther pixel of every discontinuous neighbour pair.
  auto cut = [&](float za, float zb, uint8_t& ba, uint8_t& bb) {
    const float zn = std::min(za, zb);
    if (std::fabs(za - zb) > zn * (rel + kn * zn)) (za > zb ? ba : bb) = 0;
  };
  for (int v = 0; v < H; ++v) {
    const float* d = filtered_.ptr<float>(v);
    const float* dn = v + 1 < H ? filtered_.ptr<float>(v + 1) : nullptr;
    uint8_t* b = binary_.ptr<uint8_t>(v);
    uint8_t* bn = v + 1 < H ? binary_.ptr<uint8_t>(v + 1) : nullptr;
    for (int u = 0; u < W; ++u) {
      const bool valid = d[u] >= lo && d[u] <= hi;
      if (!valid) continue;
      if (u + 1 < W && d[u + 1] >= lo && d[u + 1] <= hi) cut(d[u], d[u + 1], b[u], b[u + 1]);
      if (dn && dn[u] >= lo && dn[u] <= hi) cut(d[u], dn[u], b[u], bn[u]);
    }
  }
  // Plain labelling plus one pass for box and area: OpenCV's WithStats
  // variant costs ~6x more on these images.
  const int n = cv::connectedComponents(binary_, labels_, 4, CV_32S);
  if (n <= 1) return out;
  stats_.assign(static_cast<size_t>(n), ComponentStats{});
  for (int v = 0; v < H; ++v) {
    const int* l = labels_.ptr<int>(v);
    for (int u = 0; u < W; ++u) {
      if (l[u] == 0) continue;
      ComponentStats& c = stats_[static_cast<size_t>(l[u])];
      c.u0 = std::min(c.u0, u);
      c.u1 = std::max(c.u1, u);
      c.v0 = std::min(c.v0, v);
      c.v1 = std::max(c.v1, v);
      ++c.area;
    }
  }
  const int m = p_.border_margin_px;
  for (int i = 1; i < n; ++i) {
    const ComponentStats& st = stats_[static_cast<size_t>(i)];
    const int x = st.u0, y = st.v0, w = st.u1 - st.u0 + 1, h = st.v1 - st.v0 + 1;
    const int area = st.area;
    if (area < p_.min_area_px) continue;
    if (p_.reject_border && (x < m || y < m || x + w > W - m || y + h > H - m)) continue;
    // Depths at which this box could have a drone's metric size; none in the
    // detection range (trunks, ground, specks) -> reject before reading depth.
    const double z_lo = std::max({p_.min_depth, p_.min_metric_width * K.fx / w, p_.min_metric_height * K.fy / h});
    const double z_hi =
        std::min({p_.max_detection_depth, p_.max_metric_width * K.fx / w, p_.max_metric_height * K.fy / h});
    if (z_lo > z_hi) continue;
    double sum = 0.0, sum2 = 0.0;
    for (int v = y; v < y + h; ++v) {
      const int* l = labels_.ptr<int>(v);
      const float* d = filtered_.ptr<float>(v);
      for (int u = x; u < x + w; ++u) {
        if (l[u] == i) {
          sum += d[u];
          sum2 += double(d[u]) * d[u];
        }
      }
    }
    const double z = sum / area;
    if (z > p_.max_detection_depth) continue;
    const double z_std = std::sqrt(std::max(0.0, sum2 / area - z * z));
    const double metric_w = w * z / K.fx;
    const double metric_h = h * z / K.fy;
    if (metric_w < p_.min_metric_width || metric_w > p_.max_metric_width) continue;
    if (metric_h < p_.min_metric_height || metric_h > p_.max_metric_height) continue;
    const double fill = double(area) / (double(w) * h);
    if (fill < p_.min_fill) continue;
    if (z_std > p_.max_depth_std + 2.0 * p_.noise_k * z * z) continue;
    // A piece of a taller structure (a trunk cut by noise) continues above or
    // below the box at about the same depth; a flying drone does not.
    const float tol = static_cast<float>(z * (rel + kn * z));
    int continued = 0, probed = 0;
    for (const int row : {y - 2, y + h + 1}) {
      if (row < 0 || row >= H) continue;
      const float* d = filtered_.ptr<float>(row);
      for (int u = x; u < x + w; ++u) {
        ++probed;
        continued += (d[u] >= lo && d[u] <= hi && std::fabs(d[u] - z) < tol) ? 1 : 0;
      }
    }
    if (probed > 0 && continued > p_.max_continuation * probed) continue;
    BoxCandidate c;
    c.box = {x, y, w, h};
    c.score = std::min(1.0, fill / 0.785);  // an ellipse fills pi/4 of its box
    cv::compare(labels_(cv::Rect(x, y, w, h)), i, c.mask, cv::CMP_EQ);
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace swarmsight::perception
