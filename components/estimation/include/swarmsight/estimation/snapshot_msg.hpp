#pragma once
// DriftFilterSnapshot <-> swarmsight_msgs/FilterSnapshot, shared by the
// drift_estimator component and its tests.
//
// Encoding (FilterSnapshot.idl): drone_ids, drift (3n), covariance_upper as in
// DriftFilterSnapshot; last_time (n) with NaN for a drone that has no odometry
// yet (LastOdometry::valid == false); last_position 9 per drone: the raw VIO
// position, the low-passed position and the distance anchor of the
// travelled-distance estimate (LastOdometry; docs/algorithms_drift_filter.md),
// 3 each — a message with 3 per drone (the format before the distance model)
// is accepted with smoothed = anchor = raw, which forgets at most
// distance_step plus the smoothing lag of distance. LastOdometry::t_first is
// not sent (it only matters for 3τ after a drone's first odometry): a
// resumed filter takes it as −∞. Counters in the order of
// kSnapshotCounterNames. The IDL comment still says "3 each": the sequence is
// unbounded, so no type change was needed.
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
  p.reserve(9 * s.last_odometry.size());
  for (const auto& o : s.last_odometry) {
    t.push_back(o.valid ? o.t : std::numeric_limits<double>::quiet_NaN());
    for (const Eigen::Vector3d* v : {&o.p_WB_vio, &o.p_smoothed, &o.p_anchor})
      for (int k = 0; k < 3; ++k) p.push_back(o.valid ? (*v)[k] : 0.0);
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
  const std::size_t per_drone = n == 0 ? 9 : m.last_position().size() / n;
  if (m.last_time().size() != n || (per_drone != 9 && per_drone != 3) || m.last_position().size() != per_drone * n) {
    error = "last_time/last_position have " + std::to_string(m.last_time().size()) + "/" +
            std::to_string(m.last_position().size()) + " numbers for " + std::to_string(n) +
            " drones (expected n and 9n, or 3n before the distance model)";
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
    const double* q = m.last_position().data() + per_drone * i;
    o.p_WB_vio = Eigen::Vector3d(q[0], q[1], q[2]);
    o.p_smoothed = per_drone == 9 ? Eigen::Vector3d(q[3], q[4], q[5]) : o.p_WB_vio;
    o.p_anchor = per_drone == 9 ? Eigen::Vector3d(q[6], q[7], q[8]) : o.p_WB_vio;
  }
  auto fields = counter_fields(s.counters);
  for (std::size_t k = 0; k < fields.size(); ++k) *fields[k] = m.counters()[k];
  return s;
}

/// [B] a snapshot's serialized size (CDR with its encapsulation, without the
/// RTPS headers), as the generated type support computes it: the drift
/// estimator's SnapshotPacer paces the next snapshot by it, so the snapshots'
/// bytes per second stay under snapshot_max_bytes_per_s. 9n²/2 + O(n)
/// doubles: 360 kB at n = 100.
inline std::size_t payload_bytes(const swarmsight_msgs::msg::FilterSnapshot& m) {
  static swarmsight::msgs::Traits<swarmsight_msgs::msg::FilterSnapshot>::PubSubType type;  // sizes only: no state
  return type.getSerializedSizeProvider(const_cast<swarmsight_msgs::msg::FilterSnapshot*>(&m))();
}

}  // namespace swarmsight::components
