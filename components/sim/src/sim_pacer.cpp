#include "swarmsight/sim/sim_pacer.hpp"

#include <algorithm>

namespace swarmsight::sim {

double SimPacer::next_preflight_tick(double w) {
  if (!preflight_started_) return -1.0;
  // The target is fixed per wall time: at most max_step past where this call began.
  if (preflight_target_ < 0.0) preflight_target_ = std::min((w - preflight_wall0_) * speed_, preflight_time() + max_step_);
  if (preflight_time() + tick_ > preflight_target_ + 1e-12) {
    preflight_target_ = -1.0;
    return -1.0;
  }
  ++preflight_ticks_;
  return preflight_time();
}

double SimPacer::flight_due(double w, double now) {
  double due = (w - flight_wall0_) * speed_;
  if (due - now > max_step_) {
    flight_wall0_ += (due - now - max_step_) / speed_;
    due = now + max_step_;
  }
  return due;
}

double SimPacer::drain_time(double w, double w_end, double end, double drain) const {
  return end + std::min(drain, (w - w_end) * speed_);
}

}  // namespace swarmsight::sim
