#pragma once
// VIO resets that a flight stack reports (PX4's VehicleOdometry.reset_counter),
// shared in one container from the component that reads them (px4_bridge) to
// the one that puts them on the radio (state_publisher, DroneState.vio_reset_count).
// The count goes with the VIO stamp it first applies to, so a state carries the
// count of the very pose it shares, whatever the two components' rates.
// Thread-safe (the two components run on different executors).
#include <cstdint>
#include <deque>
#include <mutex>
#include <utility>

namespace swarmsight {

class VioResetLog {
 public:
  static constexpr const char* kName = "px4_bridge.vio_resets";  ///< blackboard name

  /// From VIO stamp `t` [s] on, `count` resets have happened (count grows).
  void record(double t, std::uint32_t count) {
    std::lock_guard<std::mutex> lock(mu_);
    entries_.emplace_back(t, count);
    if (entries_.size() > kKeep) entries_.pop_front();
  }
  /// Resets up to and including the pose stamped `t` [s].
  std::uint32_t count_at(double t) const {
    std::lock_guard<std::mutex> lock(mu_);
    std::uint32_t c = 0;
    for (const auto& [ts, n] : entries_)
      if (ts <= t) c = n;
    return c;
  }

 private:
  static constexpr std::size_t kKeep = 64;  ///< resets are rare; the newest few suffice
  mutable std::mutex mu_;
  std::deque<std::pair<double, std::uint32_t>> entries_;
};

}  // namespace swarmsight
