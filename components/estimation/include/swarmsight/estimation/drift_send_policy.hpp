#pragma once
// Whether the leader publishes a /swarm/drift message now, and which drones
// it lists (issue 18, the radio's byte budget). Sending every drone's estimate
// at every publication costs 16 Hz · (384 + 100·n) B/s at the leader (12.8 kB/s
// of its 28.4 kB/s radio share in line4, measured), though between updates
// the means do not move at all (propagation only grows P). A drone's entry is
// news only when what a corrector would do with it has changed:
//   ‖x − x_sent‖ > tolerance_m                     (the corrected position moves), or
//   |σ − σ_sent| > sigma_tolerance · σ_sent,  σ = √tr P   (its uncertainty moved), or
//   t − t_sent ≥ refresh_s                         (a refresh: late joiners,
//                                                   samples a lossy link lost), or
//   it was never sent (or reset() was called: a new leader term).
// A message goes out only when some drone's entry is news. By default it then
// lists every drone (`partial: false`), so every message is complete and a
// reader may take the last one as the whole estimate; `drift_partial: true`
// lists only the news (bytes ∝ news instead of n, for large swarms; readers
// keep the latest entry per drone, as the corrector and viz_bridge do).
// The cost is bounded staleness: a corrector's drift is at most tolerance_m
// away from the leader's, or at most refresh_s old. tolerance_m = 0 publishes
// every drone every time (the earlier behaviour).
// Pure: no DDS, time is an argument.
#include <cstddef>
#include <map>
#include <vector>

#include <Eigen/Core>

#include "swarmsight/common/params.hpp"
#include "swarmsight/estimation/drift_filter.hpp"

namespace swarmsight::estimation {

struct DriftSendParams {
  double tolerance_m = 0.01;     ///< [m] drift change that is news (≪ the ~0.2 m noise floor per pair)
  double sigma_tolerance = 0.1;  ///< [1] relative change of √tr P that is news
  double refresh_s = 1.0;        ///< [s] every drone is listed at least this often
  bool partial = false;          ///< list only the news (true) or every drone (false)

  template <class V>
  void visit(V& v) {
    v("drift_tolerance_m", tolerance_m, "m",
      "a drone's drift is sent again when it moved more than this (0: every drone in every message)",
      params::non_negative());
    v("drift_sigma_tolerance", sigma_tolerance, "1", "... or when sqrt(trace P) changed by more than this fraction",
      params::non_negative());
    v("drift_refresh_s", refresh_s, "s", "every drone's drift is sent at least this often", params::range(0.01, 3600));
    v("drift_partial", partial, "", "list only drones whose estimate is news (readers merge per drone)");
  }
};

class DriftSendPolicy {
 public:
  struct Entry {
    DroneId id = 0;
    Eigen::Vector3d x = Eigen::Vector3d::Zero();  ///< [m] drift
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();  ///< [m²] its covariance
  };

  explicit DriftSendPolicy(const DriftSendParams& p) : p_(p) {}

  /// Indices into `current` of the entries to send at time t [s] (empty: no
  /// message); they are remembered as sent (publish what it returns).
  std::vector<std::size_t> select(const std::vector<Entry>& current, double t);
  /// Forget what was sent: the next select() lists every drone (new term, new readers).
  void reset() { sent_.clear(); }

  /// Counters: entries listed, entries left out as no news.
  std::size_t listed() const { return listed_; }
  std::size_t skipped() const { return skipped_; }

 private:
  struct Sent {
    Eigen::Vector3d x;
    double sigma;
    double t;
  };
  DriftSendParams p_;
  std::map<DroneId, Sent> sent_;
  std::size_t listed_ = 0, skipped_ = 0;
};

/// The failover snapshot's share of the radio (issue 18). A snapshot carries
/// the packed upper covariance, 3n(3n+1)/2 doubles: 1.3 kB at n = 4 but
/// ~360 kB at n = 100, every second at snapshot_rate_hz = 1. The pacer sends
/// one at most every max(1/rate_hz, S/max_bytes_per_s) seconds, S the size
/// of the last one sent, so the snapshot's bytes per second stay under
/// max_bytes_per_s whatever n (the period grows as n²: 1 s up to n ≈ 5 at
/// 2000 B/s, 19 s at n = 32, 3 min at n = 100). The cost is the failover's:
/// a new leader resumes from an older snapshot and the updates since are lost
/// (its covariance grows over the gap by propagation, so it stays consistent).
/// max_bytes_per_s = 0: no cap (snapshot_rate_hz alone). Pure: time is an argument.
class SnapshotPacer {
 public:
  SnapshotPacer(double rate_hz, double max_bytes_per_s) : rate_hz_(rate_hz), max_bytes_per_s_(max_bytes_per_s) {}

  /// May a snapshot go out at time t [s]? (The first one always may.) Asked
  /// by a timer at rate_hz: half a tick of slack, so a timer that fires a
  /// little early does not skip a whole tick.
  bool due(double t) const { return !sent_ || t - last_t_ >= interval_s() - 0.5 / rate_hz_ || t < last_t_; }
  /// A snapshot of `bytes` went out at t.
  void sent(double t, std::size_t bytes) {
    sent_ = true;
    last_t_ = t;
    last_bytes_ = bytes;
  }
  /// [s] the period that applies after the last snapshot sent.
  double interval_s() const {
    const double by_rate = 1.0 / rate_hz_;
    if (max_bytes_per_s_ <= 0.0) return by_rate;
    const double by_bytes = static_cast<double>(last_bytes_) / max_bytes_per_s_;
    return by_bytes > by_rate ? by_bytes : by_rate;
  }

 private:
  double rate_hz_, max_bytes_per_s_;
  bool sent_ = false;
  double last_t_ = 0.0;
  std::size_t last_bytes_ = 0;
};

}  // namespace swarmsight::estimation
