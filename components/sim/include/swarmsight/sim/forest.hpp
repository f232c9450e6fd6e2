#pragma once
// The simulated forest: tree trunks as vertical cylinders standing on z = 0.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "swarmsight/sim/sim_params.hpp"

namespace swarmsight::sim {

struct Tree {
  double x = 0.0;       ///< [m] W
  double y = 0.0;       ///< [m] W
  double radius = 0.2;  ///< [m]
  double height = 6.0;  ///< [m] the trunk spans z in [0, height]
};

/// Trees sorted by x, so queries look only at the trees near a point.
class Forest {
 public:
  Forest() = default;
  explicit Forest(std::vector<Tree> trees);

  const std::vector<Tree>& trees() const { return trees_; }
  std::size_t size() const { return trees_.size(); }

  /// Index of a tree that a sphere of `radius` at p_W touches (horizontal
  /// distance < tree radius + radius and 0 <= z <= height + radius), if any.
  std::optional<std::size_t> contact(const Eigen::Vector3d& p_W, double radius) const;

  /// Smallest surface-to-surface horizontal distance from a sphere of
  /// `radius` at p_W to any trunk within `search` metres (+inf if none), and
  /// the index of that tree.
  double clearance(const Eigen::Vector3d& p_W, double radius, double search, std::size_t* index = nullptr) const;

  /// True if the segment a_W -> b_W passes through a trunk inflated by
  /// `margin` (for line-of-sight / occlusion tests of the geometric detector).
  bool segment_blocked(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W, double margin = 0.0) const;

  /// Points on trunk surfaces that a level forward camera at p_WC with heading
  /// `yaw` would see: within `range`, inside the horizontal and vertical FoV
  /// [rad], on the side of each trunk facing the camera, every `spacing`
  /// metres around and up the trunk; with `occlusion`, points hidden behind
  /// another trunk are dropped. For filling a known map (local_mapper) from
  /// the true obstacles without rendering depth images.
  std::vector<Eigen::Vector3d> visible_surface_points(const Eigen::Vector3d& p_WC, double yaw, double fov_h,
                                                      double fov_v, double range, double spacing,
                                                      bool occlusion = true) const;

  /// Calls f(index, tree) for every tree whose x is within [x_lo, x_hi].
  template <class F>
  void for_each_in_x(double x_lo, double x_hi, F&& f) const {
    for (std::size_t i = lower_bound(x_lo - max_radius_); i < trees_.size() && trees_[i].x <= x_hi + max_radius_; ++i)
      f(i, trees_[i]);
  }

 private:
  std::size_t lower_bound(double x) const;
  std::vector<Tree> trees_;
  double max_radius_ = 0.0;
};

/// What the generator did (rejection sampling may run out of room).
struct ForestStats {
  int placed = 0;
  int placed_in_lane = 0;
  int requested = 0;
};

/// Seeded forest: `trees - lane_trees` trunks uniformly in the region outside
/// the lane (|y| - r >= lane_half_width), `lane_trees` inside it, every pair at
/// least min_gap apart (rejection sampling, bounded tries; `stats` says if
/// fewer fit). Same params and seed => same forest, on every platform.
Forest generate_forest(const ForestParams& params, std::uint64_t seed, ForestStats* stats = nullptr);

}  // namespace swarmsight::sim
