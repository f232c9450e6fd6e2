#include "swarmsight/planning/yaw_geometry.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "swarmsight/common/angles.hpp"

namespace swarmsight::planning {

Eigen::Matrix2d ellipse_factor(const Eigen::Matrix2d& C, double s) {
  // Eigen-decomposition of the xy covariance (paper eq. "xy covariance");
  // negative eigenvalues from round-off are clamped to 0.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
  es.computeDirect(0.5 * (C + C.transpose()));
  return es.eigenvectors() * (s * es.eigenvalues().cwiseMax(0.0)).cwiseSqrt().asDiagonal();
}

EllipseBearings ellipse_bearings(const Eigen::Vector2d& p_O, const Eigen::Vector2d& p_T,
                                 const Eigen::Matrix2d& C, double s) {
  return ellipse_bearings_from_factor(p_O, p_T, ellipse_factor(C, s));
}

EllipseBearings ellipse_bearings_from_factor(const Eigen::Vector2d& p_O, const Eigen::Vector2d& p_T,
                                             const Eigen::Matrix2d& L) {
  EllipseBearings b;
  const Eigen::Vector2d d = p_T - p_O;
  const double dist2 = d.squaredNorm();
  b.centre = dist2 > 0.0 ? std::atan2(d.y(), d.x()) : 0.0;

  // Semi-axis lengths (column norms of L, which has orthogonal columns).
  const Eigen::Vector2d sq = L.colwise().norm().transpose();
  const double det_L = L.determinant();
  const Eigen::Vector2d g = L.transpose() * Eigen::Vector2d(-d.y(), d.x());  // Lᵀ Jᵀ d
  const double g_norm = g.norm();

  const double scale2 = dist2 + sq.squaredNorm();
  if (scale2 == 0.0) {  // observer on a zero-size ellipse
    b.observer_inside = true;
  } else if (g_norm <= 1e-12 * scale2) {
    // Degenerate: zero covariance, or a segment-shaped ellipse whose line
    // passes through the observer. Inside iff the observer is on the segment.
    b.observer_inside = dist2 <= sq.maxCoeff() * sq.maxCoeff() && sq.maxCoeff() > 0.0;
    if (!b.observer_inside) {
      b.lo = b.hi = b.centre;
      return b;
    }
  } else if (g_norm <= std::abs(det_L)) {
    b.observer_inside = true;
  }
  if (b.observer_inside) {
    b.lo = b.centre - kPi;
    b.hi = b.centre + kPi;
    return b;
  }

  // Tangent points: gᵀc'(φ) = g_y cos φ − g_x sin φ = |g| cos(φ + δ) = −det L.
  const double delta = std::atan2(g.x(), g.y());
  const double half = std::acos(std::clamp(-det_L / g_norm, -1.0, 1.0));
  double r_lo = 0.0, r_hi = 0.0;
  for (const double phi : {-delta + half, -delta - half}) {
    const Eigen::Vector2d x = d + L * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    const double r = angle_diff(std::atan2(x.y(), x.x()), b.centre);
    r_lo = std::min(r_lo, r);
    r_hi = std::max(r_hi, r);
  }
  b.lo = b.centre + r_lo;
  b.hi = b.centre + r_hi;
  return b;
}

YawSolution solve_yaw(const Eigen::Vector2d& p_O, double current_yaw, const Eigen::Vector2d& p_T,
                      const Eigen::Matrix2d& C, double s, double horizontal_fov) {
  return solve_yaw_from_factor(p_O, current_yaw, p_T, ellipse_factor(C, s), horizontal_fov);
}

YawSolution solve_yaw_from_factor(const Eigen::Vector2d& p_O, double current_yaw,
                                  const Eigen::Vector2d& p_T, const Eigen::Matrix2d& L,
                                  double horizontal_fov) {
  YawSolution sol;
  sol.bearings = ellipse_bearings_from_factor(p_O, p_T, L);
  const EllipseBearings& b = sol.bearings;
  const double h = 0.5 * horizontal_fov;
  const double psi = wrap_angle(current_yaw);

  double desired = psi;
  if (b.observer_inside) {
    sol.partial = true;
    if ((p_T - p_O).squaredNorm() > 0.0) desired = b.centre;
  } else if (b.hi - b.lo > 2.0 * h) {
    sol.partial = true;
    desired = 0.5 * (b.lo + b.hi);
  } else {
    // Headings that contain the whole interval: the arc [hi − h, lo + h].
    const double a = b.hi - h;
    const double arc = (b.lo + h) - a;  // >= 0
    const double into = wrap_angle(psi - a);
    // wrap_angle maps to (-pi, pi]; an arc end exactly at -pi still counts.
    const bool inside = (into >= 0.0 && into <= arc) || (into + 2.0 * kPi <= arc);
    if (!inside) {
      const double to_a = angle_diff(a, psi);        // leading edge ψ+h tangent at hi
      const double to_b = angle_diff(a + arc, psi);  // leading edge ψ−h tangent at lo
      desired = std::abs(to_a) <= std::abs(to_b) ? psi + to_a : psi + to_b;
    }
  }
  sol.desired_yaw = wrap_angle(desired);
  sol.delta = angle_diff(sol.desired_yaw, psi);
  return sol;
}

std::vector<Eigen::Vector2d> ellipse_polygon(const Eigen::Vector2d& p_T, const Eigen::Matrix2d& C,
                                             double s, int n) {
  std::vector<Eigen::Vector2d> out;
  if (n <= 0) return out;
  const Eigen::Matrix2d L = ellipse_factor(C, s);
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double phi = 2.0 * kPi * k / n;
    out.push_back(p_T + L * Eigen::Vector2d(std::cos(phi), std::sin(phi)));
  }
  return out;
}

}  // namespace swarmsight::planning
