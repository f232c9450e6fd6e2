#pragma once
// The time a component sees. ROS 2 convention: with use_sim_time the clock
// follows the last /clock message (rosgraph_msgs/Clock, published by the
// simulator); otherwise it is the system (wall) clock. Stamps in messages come
// from here; timers run on it (see Executor).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <vector>

#include "builtin_interfaces/msg/Time.h"

namespace swarmsight::runtime {

class Clock {
 public:
  enum class Source { kSystem, kSim };
  explicit Clock(Source source = Source::kSystem) : source_(source) {}

  Source source() const { return source_; }
  bool is_sim() const { return source_ == Source::kSim; }

  /// Seconds: system = Unix time; sim = last /clock value (0 before the first).
  double now() const;
  /// True once the clock has a meaningful time (always for system time).
  bool started() const { return !is_sim() || sim_started_.load(); }

  /// Sim clocks only: set by the /clock subscription. Time never goes back:
  /// an older /clock is ignored and counted (returns false).
  bool set_sim_time(double t);
  uint64_t sim_time_backwards() const { return backwards_.load(); }

  /// Called (from the /clock thread) whenever sim time advances, so executors
  /// waiting on sim-time timers wake up.
  void on_advance(std::function<void()> fn);

 private:
  Source source_;
  std::atomic<double> sim_now_{0.0};
  std::atomic<bool> sim_started_{false};
  std::atomic<uint64_t> backwards_{0};
  std::mutex mu_;
  std::vector<std::function<void()>> listeners_;
};

/// builtin_interfaces/Time from seconds (negative clamps to 0).
builtin_interfaces::msg::Time to_msg_time(double t);
double from_msg_time(const builtin_interfaces::msg::Time& t);

}  // namespace swarmsight::runtime
