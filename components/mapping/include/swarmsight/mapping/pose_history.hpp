#pragma once
// A short history of VIO poses for looking up the sensor pose at a
// measurement's stamp (pure, no DDS; time is an argument).
//
// at(t, max_gap): when samples on both sides of t lie within max_gap of it,
// the pose is interpolated (position linearly, orientation by slerp): a depth
// image stamped between two 100-200 Hz odometry samples gets the pose of its
// own instant, not one 5 ms off (5 cm of position error at 1 m/s... and a yaw
// error that moves a trunk 3 m away by centimetres while the drone turns).
// Otherwise the nearest sample within max_gap; nullopt if there is none.
#include <cmath>
#include <optional>

#include "swarmsight/common/stamped_history.hpp"

namespace swarmsight::mapping {

using StampedPose = common::StampedPose;

class PoseHistory {
 public:
  explicit PoseHistory(double keep_s = 2.0) : keep_s_(keep_s) {}

  /// Adds a sample; false (nothing stored) for NaN/Inf or a zero quaternion.
  /// A sample older than the newest means the clock jumped back (a sim
  /// restart): the history is cleared and starts again from it.
  bool add(double t, const Eigen::Vector3d& p_WB, const Eigen::Quaterniond& q_WB) {
    const StampedPose s{t, p_WB, q_WB};
    if (!common::valid_pose(s)) return false;
    if (!poses_.empty() && t < poses_.back().t) poses_.clear();
    poses_.insert({t, p_WB, q_WB.normalized()});
    poses_.prune(t - keep_s_);
    return true;
  }

  std::optional<StampedPose> at(double t, double max_gap) const {
    if (!std::isfinite(t)) return std::nullopt;
    const auto [before, after] = poses_.bracket(t);
    const bool b_ok = before && t - before->t <= max_gap;
    const bool a_ok = after && after->t - t <= max_gap;
    if (b_ok && a_ok) return common::interpolate(*before, *after, t);
    if (b_ok) return *before;
    if (a_ok) return *after;
    return std::nullopt;
  }

  bool empty() const { return poses_.empty(); }
  std::size_t size() const { return poses_.size(); }

 private:
  double keep_s_;
  common::StampedHistory<StampedPose> poses_;
};

}  // namespace swarmsight::mapping
