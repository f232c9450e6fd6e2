#include "swarmsight/px4/clock_map.hpp"

#include <cmath>

namespace swarmsight::px4 {

bool ClockMap::observe(std::uint64_t stamp_us, double t_rx) {
  if (!p_.measure) return false;
  const double d = t_rx - 1e-6 * static_cast<double>(stamp_us);
  bool jumped = false;
  if (!window_.empty() && std::abs(d - window_.front().d) > p_.jump_s) {
    window_.clear();
    jumped = true;
  }
  while (!window_.empty() && window_.back().d >= d) window_.pop_back();
  window_.push_back({t_rx, d});
  while (window_.size() > 1 && window_.front().t_rx < t_rx - p_.window_s) window_.pop_front();
  return jumped;
}

double ClockMap::to_ours(std::uint64_t stamp_us) const { return 1e-6 * static_cast<double>(stamp_us) + offset(); }

std::uint64_t ClockMap::to_px4(double t_ours) const {
  const double us = std::round((t_ours - offset()) * 1e6);
  return us <= 0.0 ? 0 : static_cast<std::uint64_t>(us);
}

}  // namespace swarmsight::px4
