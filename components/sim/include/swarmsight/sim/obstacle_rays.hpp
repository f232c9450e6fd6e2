#pragma once
// The simulator's depth-like obstacle points (world_sim's /drone_<i>/obstacles):
// a fan of rays_h × rays_v rays across the camera's horizontal FoV and
// ±fov_v/2 in elevation, each ending at the first trunk it hits (an occupied
// end point) or, when it hits nothing within `range`, at range + 1 m — beyond
// the mapper's max_range (= range), so that ray only clears free space. That
// is what a depth camera gives a mapper.
#include <vector>

#include <Eigen/Core>

#include "swarmsight/sim/forest.hpp"

namespace swarmsight::sim {

struct ObstacleFan {
  int rays_h = 41;        ///< [1] rays across the horizontal FoV (>= 2)
  int rays_v = 9;         ///< [1] ray rows (1 = horizontal only)
  double fov_h = 1.396;   ///< [rad] horizontal spread (the camera's FoV)
  double fov_v = 0.28;    ///< [rad] vertical spread
  double range = 8.0;     ///< [m] hits beyond this are free rays
};

/// End points (W) of the fan from o_W with heading yaw [rad], row-major by
/// azimuth then elevation (rays_h × rays_v points).
std::vector<Eigen::Vector3d> obstacle_ray_ends(const Forest& forest, const Eigen::Vector3d& o_W, double yaw,
                                               const ObstacleFan& fan);

}  // namespace swarmsight::sim
