#pragma once
// How the simulator's clock follows wall time (world_sim): `speed` sim
// seconds per wall second, but never more than `max_step` sim seconds per
// callback, so a stalled process does not burst and a CPU-bound run simply
// runs slower than requested. Three stretches:
//   pre-flight  clock 0, 1·tick, 2·tick, ... (an integer count of VIO ticks:
//               no summed rounding), from the wall time the readers matched;
//   flight      world time 0 at the wall time the swarm was operational; when
//               behind, the schedule slips (its wall origin moves);
//   drain       world time end .. end + drain after the flight.
// Pure: wall times in [s], sim times out.
#include <cstdint>

namespace swarmsight::sim {

class SimPacer {
 public:
  SimPacer(double speed, double max_step, double tick) : speed_(speed), max_step_(max_step), tick_(tick) {}

  /// Starts the pre-flight clock at wall time w (idempotent).
  void start_preflight(double w) {
    if (!preflight_started_) preflight_started_ = true, preflight_wall0_ = w;
  }
  bool preflight_started() const { return preflight_started_; }
  /// The next pre-flight tick due by wall time w, or a negative number when
  /// none is (call until negative); ticks lie on the VIO tick grid.
  double next_preflight_tick(double w);
  /// [s] clock time of the last pre-flight tick (0 before the first).
  double preflight_time() const { return static_cast<double>(preflight_ticks_) * tick_; }

  /// The flight's world time 0 is wall time w.
  void start_flight(double w) { flight_wall0_ = w; }
  /// World time due at wall w given the world's current time `now`: at most
  /// now + max_step; the schedule slips by what it could not do.
  double flight_due(double w, double now);

  /// Drain: world time at wall w after the flight ended at world time `end`
  /// (wall w_end), capped at end + drain.
  double drain_time(double w, double w_end, double end, double drain) const;

 private:
  double speed_, max_step_, tick_;
  bool preflight_started_ = false;
  double preflight_wall0_ = 0.0, flight_wall0_ = 0.0, preflight_target_ = -1.0;
  std::int64_t preflight_ticks_ = 0;
};

}  // namespace swarmsight::sim
