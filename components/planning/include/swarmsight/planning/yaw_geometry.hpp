#pragma once
// Yaw from the confidence ellipse of the target's estimated position (paper
// section V-B, eq. "elliptical" and Fig. "cover"). Pure 2-D geometry in the
// horizontal plane of the world frame W; angles in rad, counter-clockwise
// positive (z up).
#include <vector>

#include <Eigen/Core>

namespace swarmsight::planning {

/// The horizontal bearings an ellipse occupies, seen from an observer.
struct EllipseBearings {
  /// Bearing to the ellipse centre (the target's estimated position), wrapped.
  double centre = 0.0;
  /// Bearings of the two tangent rays, lo <= centre <= hi, NOT wrapped (so
  /// hi - lo is the angular width, < pi when the observer is outside).
  double lo = 0.0;
  double hi = 0.0;
  /// The observer is inside (or on) the ellipse: every bearing may hold the
  /// target; lo/hi are centre -/+ pi.
  bool observer_inside = false;
};

/// Angular interval of the ellipse {x : (x - p_T)ᵀ (s·C)⁻¹ (x - p_T) <= 1}
/// seen from p_O. With C = V Λ Vᵀ and L = V (sΛ)^½ the boundary is
/// x(φ) = p_T + L (cos φ, sin φ); its bearing from p_O is extremal where
/// (d + L c(φ)) × L c'(φ) = 0, i.e. gᵀc'(φ) = −det L with g = Lᵀ Jᵀ d,
/// d = p_T − p_O: two closed-form solutions φ = −δ ± acos(−det L / |g|).
/// The observer is inside iff |g| <= |det L| (|g| = |det L|·|L⁻¹d|).
/// A singular C (zero, or a segment) is handled: zero covariance gives the
/// single bearing to p_T. Preconditions: finite inputs, C symmetric (negative
/// eigenvalues from round-off are clamped to 0), s >= 0.
EllipseBearings ellipse_bearings(const Eigen::Vector2d& p_O, const Eigen::Vector2d& p_T,
                                 const Eigen::Matrix2d& C, double s);

/// L = V·diag(sqrt(s·λ)) for C = V Λ Vᵀ: maps the unit circle onto the
/// ellipse boundary. Both orderings of a pair share it (cov(x̂_i − x̂_j) is
/// symmetric in i, j), so the planner computes it once.
Eigen::Matrix2d ellipse_factor(const Eigen::Matrix2d& C, double s);

/// ellipse_bearings with a precomputed factor L (see ellipse_factor).
EllipseBearings ellipse_bearings_from_factor(const Eigen::Vector2d& p_O, const Eigen::Vector2d& p_T,
                                             const Eigen::Matrix2d& L);

struct YawSolution {
  double desired_yaw = 0.0;  ///< [rad] wrapped to (-pi, pi]
  double delta = 0.0;        ///< [rad] angle_diff(desired_yaw, current_yaw), the turn
  /// The whole ellipse does not fit in the FoV (wider than it, or the
  /// observer is inside it): the FoV is centred on it instead.
  bool partial = false;
  EllipseBearings bearings;
};

/// The least rotation from `current_yaw` that puts the whole ellipse inside
/// the horizontal FoV [ψ − fov/2, ψ + fov/2]: ψ must lie in the arc
/// [hi − fov/2, lo + fov/2]; if the current heading is in it there is no turn,
/// otherwise the nearer end is taken, where the leading FoV edge (the one
/// turning toward the target) is tangent to the far side of the ellipse.
/// Wider than the FoV: centred on (lo + hi)/2, partial. Observer inside:
/// centred on the bearing to p_T, partial (if p_O == p_T, no turn).
YawSolution solve_yaw(const Eigen::Vector2d& p_O, double current_yaw, const Eigen::Vector2d& p_T,
                      const Eigen::Matrix2d& C, double s, double horizontal_fov);

/// solve_yaw with a precomputed factor L (see ellipse_factor).
YawSolution solve_yaw_from_factor(const Eigen::Vector2d& p_O, double current_yaw,
                                  const Eigen::Vector2d& p_T, const Eigen::Matrix2d& L,
                                  double horizontal_fov);

/// `n` points on the boundary of the confidence ellipse around p_T (for the
/// /swarm/markers LINE_STRIP of the 95% ellipse; close it by repeating the first).
std::vector<Eigen::Vector2d> ellipse_polygon(const Eigen::Vector2d& p_T, const Eigen::Matrix2d& C,
                                             double s, int n);

}  // namespace swarmsight::planning
