#pragma once
// Watches one sensor stream (VIO odometry, camera images) for the faults a
// component must see and report rather than silently live with
// (docs/reliability.md, "Clock and sensor faults"):
//   * silence: no new sample for more than `timeout_s` of the component's clock
//     after the first one (a camera or VIO driver that stopped) -> one
//     kStalled event per silence, kResumed on the next sample;
//   * a sample stamped exactly as the previous one (a driver re-sending) ->
//     kDuplicate;
//   * a sample stamped before the previous one (reordered or a driver
//     restart) -> kBackwards.
// Pure: the caller passes its clock's time; no locking (one owner thread).
#include <cstdint>

namespace swarmsight {

class StreamWatchdog {
 public:
  enum class Stamp { kNewer, kDuplicate, kBackwards };
  struct Sample {
    Stamp stamp = Stamp::kNewer;
    bool resumed = false;  ///< the first sample after a stall
  };
  enum class Event { kNone, kStalled };

  /// timeout_s > 0 [s]; 0 or less never reports a stall.
  explicit StreamWatchdog(double timeout_s = 1.0) : timeout_s_(timeout_s) {}

  /// A sample stamped `stamp` [s] arrived at `now` [s] (caller's clock).
  /// Only kNewer samples move the reference stamp forward and count as life.
  Sample on_sample(double stamp, double now) {
    Sample s;
    if (have_ && stamp == last_stamp_) {
      s.stamp = Stamp::kDuplicate;
      ++duplicates_;
    } else if (have_ && stamp < last_stamp_) {
      s.stamp = Stamp::kBackwards;
      ++backwards_;
    } else {
      // Only news keeps the stream alive: a driver stuck re-sending one
      // sample is as good as stopped.
      last_stamp_ = stamp;
      have_ = true;
      last_rx_ = now;
      if (stalled_) {
        stalled_ = false;
        s.resumed = true;
      }
    }
    return s;
  }

  /// Call periodically (a timer): kStalled once when the stream has been
  /// silent for more than timeout_s since its last sample.
  Event check(double now) {
    if (!have_ || stalled_ || !(timeout_s_ > 0.0) || !(now - last_rx_ > timeout_s_)) return Event::kNone;
    stalled_ = true;
    ++stalls_;
    return Event::kStalled;
  }

  bool stalled() const { return stalled_; }
  /// [s] since the last sample at `now` (0 before the first).
  double silent_for(double now) const { return have_ ? now - last_rx_ : 0.0; }
  std::uint64_t stalls() const { return stalls_; }
  std::uint64_t duplicates() const { return duplicates_; }
  std::uint64_t backwards() const { return backwards_; }

 private:
  double timeout_s_;
  bool have_ = false;
  bool stalled_ = false;
  double last_stamp_ = 0.0;
  double last_rx_ = 0.0;
  std::uint64_t stalls_ = 0, duplicates_ = 0, backwards_ = 0;
};

}  // namespace swarmsight
