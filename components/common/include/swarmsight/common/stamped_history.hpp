#pragma once
// A short, time-sorted history of stamped samples, and the stamped pose with
// its interpolation: what every "the pose at that image's time" lookup needs
// (the drift estimator's per-drone VIO poses, the local mapper's sensor
// poses, the world simulator's sent-VIO record). Pure: time is an argument.
//
// Samples are kept sorted by `t` with unique stamps: appending in time order
// is O(1), an out-of-order sample lands in place (O(log n + k)), and a sample
// with the stamp of one already kept replaces it. Pruning is the caller's
// choice (an age horizon, a capacity, or both); lookups give the samples that
// bracket a time, the nearest one within a tolerance, or an exact stamp.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <deque>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace swarmsight::common {

/// T has a member `double t` [s]: the stamp the history sorts by.
template <class T>
class StampedHistory {
 public:
  enum class Insert { kOk, kOutOfOrder, kReplaced };
  /// The samples around a time: before.t <= t <= after.t (either may be null).
  struct Bracket {
    const T* before = nullptr;
    const T* after = nullptr;
  };

  Insert insert(const T& s) {
    if (samples_.empty() || samples_.back().t < s.t) {
      samples_.push_back(s);
      return Insert::kOk;
    }
    auto it = std::lower_bound(samples_.begin(), samples_.end(), s.t, [](const T& a, double t) { return a.t < t; });
    if (it != samples_.end() && it->t == s.t) {
      *it = s;
      return Insert::kReplaced;
    }
    samples_.insert(it, s);
    return Insert::kOutOfOrder;
  }

  /// Drops samples older than `horizon` [s] and the oldest beyond `capacity`,
  /// but never below `min_keep` samples.
  void prune(double horizon, std::size_t capacity = static_cast<std::size_t>(-1), std::size_t min_keep = 0) {
    while (samples_.size() > min_keep && (samples_.front().t < horizon || samples_.size() > capacity))
      samples_.pop_front();
  }
  void clear() { samples_.clear(); }

  /// The last sample at or before t and the first at or after t (the same
  /// sample for an exact stamp).
  Bracket bracket(double t) const {
    Bracket b;
    auto hi = std::lower_bound(samples_.begin(), samples_.end(), t, [](const T& a, double x) { return a.t < x; });
    if (hi != samples_.end()) {
      b.after = &*hi;
      if (hi->t == t) b.before = &*hi;
    }
    if (!b.before && hi != samples_.begin()) b.before = &*(hi - 1);
    return b;
  }

  /// The sample nearest to t within `tolerance` [s], else null.
  const T* nearest(double t, double tolerance) const {
    const Bracket b = bracket(t);
    const T* best = nullptr;
    for (const T* s : {b.before, b.after})
      if (s && std::abs(s->t - t) <= tolerance && (!best || std::abs(s->t - t) < std::abs(best->t - t))) best = s;
    return best;
  }

  bool empty() const { return samples_.empty(); }
  std::size_t size() const { return samples_.size(); }
  const T& front() const { return samples_.front(); }
  const T& back() const { return samples_.back(); }
  typename std::deque<T>::const_iterator begin() const { return samples_.begin(); }
  typename std::deque<T>::const_iterator end() const { return samples_.end(); }

 private:
  std::deque<T> samples_;
};

/// A pose at a time; q_WB unit.
struct StampedPose {
  double t = 0.0;                                            ///< [s]
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();            ///< [m]
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< unit
};

/// A pose usable as a sample: finite, and a quaternion that can be normalised.
inline bool valid_pose(const StampedPose& s) {
  return std::isfinite(s.t) && s.p_WB.allFinite() && s.q_WB.coeffs().allFinite() && s.q_WB.norm() >= 1e-6;
}

/// The pose at t between a (a.t <= t) and b (t <= b.t): position linearly,
/// orientation by slerp (Eigen's takes the short way). a itself if a.t == b.t.
inline StampedPose interpolate(const StampedPose& a, const StampedPose& b, double t) {
  if (b.t == a.t) {
    StampedPose out = a;
    out.t = t;
    return out;
  }
  const double u = (t - a.t) / (b.t - a.t);
  return {t, (1.0 - u) * a.p_WB + u * b.p_WB, a.q_WB.slerp(u, b.q_WB)};
}

}  // namespace swarmsight::common
