#pragma once
// DriftFilterSnapshot <-> swarmsight_msgs/FilterSnapshot, shared by the
// drift_estimator component and its tests.
//
// Encoding (FilterSnapshot.idl): drone_ids, drift (3n), covariance_upper as in
// DriftFilterSnapshot; last_time (n) with NaN for a drone that has no odometry
// yet (LastOdometry::valid == false); last_position (3n); counters in the
// order of kSnapshotCounterNames.
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/msgs.hpp"

namespace swarmsight::components {

inline constexpr std::array<const char*, 10> kSnapshotCounterNames{
    "updates_applied",      "updates_gated",         "updates_invalid",
    "updates_unknown_drone", "updates_same_drone",   "propagations_applied",
    "propagations_first",   "propagations_invalid",  "propagations_non_increasing_time",
    "propagations_unknown_drone"};

inline std::array<std::uint64_t*, 10> counter_fields(estimation::DriftFilterCounters& c) {
  return {&c.updates_applied,       &c.updates_gated,         &c.updates_invalid,
          &c.updates_unknown_drone, &c.updates_same_drone,    &c.propagations_applied,
          &c.propagations_first,    &c.propagations_invalid,  &c.propagations_non_increasing_time,
          &c.propagations_unknown_drone};
}

/// Fills the filter part of `m` (header, leader id/term and seq are the caller's).
inline void to_msg(const estimation::DriftFilterSnapshot& s, swarmsight_msgs::msg::FilterSnapshot& m) {
  m.drone_ids(s.drone_ids);
  m.drift(s.drift);
  m.covariance_upper(s.covariance_upper);
  std::vector<double> t, p;
  t.reserve(s.last_odometry.size());
  p.reserve(3 * s.last_odometry.size());
  for (const auto& o : s.last_odometry) {
    t.push_back(o.valid ? o.t : std::numeric_limits<double>::quiet_NaN());
    for (int k = 0; k < 3; ++k) p.push_back(o.valid ? o.p_WB_vio[k] : 0.0);
  }
  m.last_time(std::move(t));
  m.last_position(std::move(p));
  estimation::DriftFilterCounters c = s.counters;
  std::vector<std::uint64_t> counts;
  for (auto* f : counter_fields(c)) counts.push_back(*f);
  m.counters(std::move(counts));
}

/// The snapshot in `m`, or nullopt with `error` set when the per-drone
/// sequences have the wrong sizes (the rest is validated by import_snapshot).
inline std::optional<estimation::DriftFilterSnapshot> from_msg(const swarmsight_msgs::msg::FilterSnapshot& m,
                                                                std::string& error) {
  const std::size_t n = m.drone_ids().size();
  if (m.last_time().size() != n || m.last_position().size() != 3 * n) {
    error = "last_time/last_position have " + std::to_string(m.last_time().size()) + "/" +
            std::to_string(m.last_position().size()) + " numbers for " + std::to_string(n) + " drones";
    return std::nullopt;
  }
  if (m.counters().size() != kSnapshotCounterNames.size()) {
    error = "counters has " + std::to_string(m.counters().size()) + " numbers, expected " +
            std::to_string(kSnapshotCounterNames.size());
    return std::nullopt;
  }
  estimation::DriftFilterSnapshot s;
  s.drone_ids = m.drone_ids();
  s.drift = m.drift();
  s.covariance_upper = m.covariance_upper();
  s.last_odometry.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& o = s.last_odometry[i];
    o.valid = !std::isnan(m.last_time()[i]);
    if (!o.valid) continue;
    o.t = m.last_time()[i];
    o.p_WB_vio = Eigen::Vector3d(m.last_position()[3 * i], m.last_position()[3 * i + 1], m.last_position()[3 * i + 2]);
  }
  auto fields = counter_fields(s.counters);
  for (std::size_t k = 0; k < fields.size(); ++k) *fields[k] = m.counters()[k];
  return s;
}

}  // namespace swarmsight::components
