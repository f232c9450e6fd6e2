#include "swarmsight/perception/geometric_detections.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "swarmsight/common/geometry.hpp"

namespace swarmsight::perception {
namespace {

// Does the open segment a -> b (parameter s in (0, 1)) hit the vertical
// cylinder? A segment that starts inside sees nothing (the renderer draws
// nothing either).
bool segment_hits_tree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const TreeCylinder& t) {
  const Eigen::Vector3d d = b - a;
  const auto s = geometry::cylinder_entry(a.x(), a.y(), a.z(), d.x(), d.y(), d.z(), t.x, t.y, t.radius, t.z_min, t.z_max);
  return s && *s < 1.0;
}

bool segment_hits_drone(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const DroneShape& d) {
  const Eigen::Matrix3d R_DW = d.R_WD.transpose();
  const Eigen::Vector3d inv_s = d.semi_axes.cwiseInverse();
  const Eigen::Vector3d o = (R_DW * (a - d.p_WD)).cwiseProduct(inv_s);
  const Eigen::Vector3d v = (R_DW * (b - a)).cwiseProduct(inv_s);
  const double A = v.squaredNorm(), B = o.dot(v), C = o.squaredNorm() - 1.0;
  if (C <= 0.0 || A < 1e-12) return false;
  const auto s = geometry::first_root(A, B, C);
  return s && *s > 0.0 && *s < 1.0;
}

}  // namespace

double visible_fraction(const Scene& scene, int observer_id, const DroneShape& target, const Eigen::Vector3d& p_WC) {
  // Sample points across the silhouette: in the plane through the centre
  // perpendicular to the line of sight, at 80% of the horizontal and vertical
  // extents (3 x 3 grid).
  const Eigen::Vector3d los = (target.p_WD - p_WC).normalized();
  Eigen::Vector3d e_h = Eigen::Vector3d::UnitZ().cross(los);
  if (e_h.norm() < 1e-9) e_h = Eigen::Vector3d::UnitX();
  e_h.normalize();
  const Eigen::Vector3d e_v = los.cross(e_h);
  const double half_w = 0.8 * std::max(target.semi_axes.x(), target.semi_axes.y());
  const double half_h = 0.8 * target.semi_axes.z();
  // Prefilter the occluders near the line of sight.
  const double reach = (target.p_WD - p_WC).norm();
  std::vector<const TreeCylinder*> trees;
  for (const auto& t : scene.trees) {
    const Eigen::Vector2d c(t.x - p_WC.x(), t.y - p_WC.y());
    if (c.norm() - t.radius < reach + half_w) trees.push_back(&t);
  }
  int visible = 0;
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      const Eigen::Vector3d q = target.p_WD + i * half_w * e_h + j * half_h * e_v;
      bool blocked = false;
      for (const TreeCylinder* t : trees)
        if ((blocked = segment_hits_tree(p_WC, q, *t))) break;
      if (!blocked) {
        for (const auto& d : scene.drones) {
          if (d.id == observer_id || d.id == target.id) continue;
          if ((blocked = segment_hits_drone(p_WC, q, d))) break;
        }
      }
      visible += blocked ? 0 : 1;
    }
  }
  return visible / 9.0;
}

std::vector<Detection> geometric_detections(const Scene& scene, int observer_id, const Eigen::Vector3d& p_WB,
                                            const Eigen::Matrix3d& R_WB, const CameraIntrinsics& K,
                                            const CameraMount& mount, const GeometricDetectionParams& p,
                                            std::mt19937_64& rng, std::vector<int>* truth_ids) {
  std::vector<Detection> out;
  if (truth_ids) truth_ids->clear();
  if (!p_WB.allFinite() || !R_WB.allFinite()) return out;
  const Eigen::Matrix3d R_WC = R_WB * mount.R_BC;
  const Eigen::Vector3d p_WC = p_WB + R_WB * mount.p_BC;
  for (const DroneShape& d : scene.drones) {
    if (d.id == observer_id || !d.p_WD.allFinite() || !d.semi_axes.allFinite()) continue;
    const Eigen::Vector3d p_CT_C = R_WC.transpose() * (d.p_WD - p_WC);
    const double z = p_CT_C.z();
    if (!(z >= p.min_depth && z <= p.max_depth)) continue;
    // Projected silhouette box, conservatively from the largest semi-axis
    // horizontally and the vertical one vertically (a flat drone seen level).
    const Eigen::Vector2d uv = K.project(p_CT_C);
    const double hw = K.fx * std::max(d.semi_axes.x(), d.semi_axes.y()) / z;
    const double hh = K.fy * d.semi_axes.z() / z;
    const double m = p.border_margin_px;
    if (uv.x() - hw < m || uv.x() + hw > K.width - 1 - m || uv.y() - hh < m || uv.y() + hh > K.height - 1 - m)
      continue;
    if (visible_fraction(scene, observer_id, d, p_WC) < p.min_visible_fraction) continue;
    Detection det;
    det.p_CT_C = p.noise.sample_C(p_CT_C, K, rng);
    det.p_BT_B = mount.R_BC * det.p_CT_C + mount.p_BC;
    det.cov_B = mount.R_BC * p.noise.covariance_C(det.p_CT_C, K) * mount.R_BC.transpose();
    det.box = {static_cast<int>(std::floor(uv.x() - hw)), static_cast<int>(std::floor(uv.y() - hh)),
               static_cast<int>(std::ceil(2 * hw)) + 1, static_cast<int>(std::ceil(2 * hh)) + 1};
    det.target_id = p.report_ids ? d.id : kAnonymousTarget;
    out.push_back(det);
    if (truth_ids) truth_ids->push_back(d.id);
  }
  return out;
}

}  // namespace swarmsight::perception
