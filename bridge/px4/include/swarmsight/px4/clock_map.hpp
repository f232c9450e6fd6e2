#pragma once
// PX4 time <-> this container's clock (pure).
//
// PX4 stamps its messages in microseconds of its own clock: time since boot,
// or, with UXRCE_DDS_SYNCT = 1, shifted by the offset the uXRCE-DDS client
// measured against the agent's clock. Neither is our clock (system time, or
// /clock under use_sim_time), so the bridge measures the offset itself: every
// sample gives  d = t_received(ours) − t_stamp(PX4)  = offset + transport delay,
// and the delay is never negative, so the smallest d of the last `window_s` is
// the offset plus the smallest delay seen (on loopback / a UART link tens of µs
// to a few ms). A stamp maps to ours as  t_ours = t_px4 + min d. The window
// lets the estimate follow the two clocks' drift (ppm) and recover from one
// early outlier; a change of the minimum by more than `jump_s` (PX4 rebooted,
// time sync switched on) restarts the estimate and is reported.
#include <cstdint>
#include <deque>
#include <optional>

namespace swarmsight::px4 {

struct ClockMapParams {
  double window_s = 10.0;  ///< [s] samples the minimum is taken over
  double jump_s = 1.0;     ///< [s] an offset change this large restarts the map
  /// false: PX4's stamps are on our clock already (offset 0): PX4 with
  /// UXRCE_DDS_SYNCT = 1 and the agent on this computer, or the simulator's
  /// PX4 peer stamping in sim time.
  bool measure = true;
};

class ClockMap {
 public:
  explicit ClockMap(const ClockMapParams& p = {}) : p_(p) {}

  /// A PX4 stamp [µs] received at our time `t_rx` [s]. Returns true when the
  /// offset jumped (the map restarted from this sample).
  bool observe(std::uint64_t stamp_us, double t_rx);
  bool valid() const { return !p_.measure || !window_.empty(); }
  /// [s] our time minus PX4 time (valid() only).
  double offset() const { return p_.measure ? window_.front().d : 0.0; }
  /// PX4 stamp [µs] -> our clock [s], and back (valid() only).
  double to_ours(std::uint64_t stamp_us) const;
  std::uint64_t to_px4(double t_ours) const;

 private:
  struct Entry {
    double t_rx;
    double d;
  };
  ClockMapParams p_;
  std::deque<Entry> window_;  ///< increasing d from the front: front() is the minimum
};

}  // namespace swarmsight::px4
