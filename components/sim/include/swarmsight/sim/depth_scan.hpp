#pragma once
// What a drone's forward depth camera measures, from the simulator's trunks,
// without rendering: a fan of rays over the camera's field of view, each
// ending at the first trunk or the ground (z = 0) within max_depth, or a
// "no return" when nothing is in range. The realistic closed loop inserts it
// into the drone's own KnownMap (mapping::KnownMap::insert_point_cloud, as the
// local_mapper does with the simulator's clouds), so the space the camera has
// not seen stays unknown for the executor's safety check. Pure.
#include <vector>

#include <Eigen/Core>

#include "swarmsight/sim/forest.hpp"

namespace swarmsight::sim {

struct DepthScanParams {
  double fov_horizontal = 1.3962634015954636;  ///< [rad]
  double fov_vertical = 1.0471975511965976;    ///< [rad]
  double max_depth = 5.0;                      ///< [m] range of a valid depth (camera_sim max_depth)
  /// [rad] angle between neighbouring rays: 0.06 rad = 0.3 m at 5 m, one
  /// 0.3 m map voxel at the camera's range (finer only costs octomap time).
  double step = 0.06;
};

struct DepthScan {
  std::vector<Eigen::Vector3d> hits_W;       ///< first surface on each ray within max_depth
  /// Rays without a surface within max_depth: the point at 2 max_depth along
  /// the ray (beyond a map's max_range = max_depth it only clears free space).
  std::vector<Eigen::Vector3d> no_return_W;
};

/// Level camera at p_WC looking along heading `yaw`.
DepthScan depth_scan(const Forest& forest, const Eigen::Vector3d& p_WC, double yaw, const DepthScanParams& p);

}  // namespace swarmsight::sim
