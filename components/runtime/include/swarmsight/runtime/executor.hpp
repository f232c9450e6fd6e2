#pragma once
// A single-threaded executor: runs posted work (DDS samples, handed over from
// Fast DDS's listener threads) and timers, one callback at a time, so a
// component's callbacks never race each other (like rclcpp's
// SingleThreadedExecutor). A container has one shared executor and, for
// components configured with `dedicated_thread: true`, one executor each.
//
// Timers run on the component clock: wall-clock timers use the monotonic clock
// (immune to wall-clock jumps); with use_sim_time they fire as /clock advances.
// A timer that falls behind fires once and re-anchors (no burst of catch-up calls).
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "swarmsight/runtime/clock.hpp"

namespace swarmsight::runtime {

class Executor {
 public:
  Executor(std::string name, Clock& clock);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// Thread-safe; runs `work` on the executor thread.
  void post(std::function<void()> work);

  /// Adds a periodic timer (period > 0 s, on the clock); returns its id.
  uint64_t add_timer(double period_s, std::function<void()> cb);
  void cancel_timer(uint64_t id);

  void start();
  /// Stops after the callback in progress; pending work is discarded.
  void stop();
  bool running() const { return running_; }
  const std::string& name() const { return name_; }

  /// Callbacks that threw (the exception is logged by the caller-supplied handler).
  uint64_t callback_errors() const { return callback_errors_; }
  void on_callback_error(std::function<void(const std::string&)> fn) { on_error_ = std::move(fn); }

 private:
  struct Timer {
    double period;
    double next;
    std::function<void()> cb;
  };
  double timer_now() const;
  void loop();
  void run_guarded(const std::function<void()>& fn);

  std::string name_;
  Clock& clock_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> work_;
  std::map<uint64_t, Timer> timers_;
  uint64_t next_timer_id_ = 1;
  bool running_ = false;
  bool stop_ = false;
  std::thread thread_;
  uint64_t callback_errors_ = 0;
  std::function<void(const std::string&)> on_error_;
};

}  // namespace swarmsight::runtime
