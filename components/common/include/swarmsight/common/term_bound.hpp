#pragma once
// How far a leader term heard from the network may be ahead of the highest
// term this drone has accepted (docs/security.md, "A forged leader term").
//
// Terms only grow, and each election adds exactly one. An election needs the
// old leader's lease to expire, so elections are at least
// `min_election_interval_s` apart; during a partition each side can elect at
// that rate. A term more than
//     accepted + slack + (now − when accepted) / min_election_interval_s
// ahead cannot come from honest elections: it is refused (and the caller counts
// it). With a partition of T seconds the healed side's term is at most
// T / min_election_interval_s ahead, which the bound allows, so partitions
// heal as before; a forged 2⁶³ (or 2⁶⁴ − 1, whose "+ 1" would wrap to 0) is
// refused. Pure logic, time passed in.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace swarmsight {

struct TermBoundParams {
  /// [1] terms allowed ahead at once (elections racing at start-up, a drone
  /// joining a swarm that already had a few failovers).
  double slack = 16.0;
  /// [s] the shortest time between two honest elections (≥ the discovery
  /// lease that must expire first); 0 disables the bound.
  double min_election_interval_s = 1.0;
};

class TermBound {
 public:
  explicit TermBound(TermBoundParams p = {}, double start_time = 0.0) : p_(p), t_accepted_(start_time) {}

  /// The highest term that may be accepted at `now`.
  uint64_t limit(double now) const {
    if (!(p_.min_election_interval_s > 0.0)) return kMaxTerm;
    const double dt = std::max(0.0, now - t_accepted_);
    const double ahead = p_.slack + dt / p_.min_election_interval_s;
    const double lim = static_cast<double>(accepted_) + ahead;
    return lim >= static_cast<double>(kMaxTerm) ? kMaxTerm : static_cast<uint64_t>(lim);
  }
  /// True if `term` may be accepted at `now` (then it becomes the reference
  /// when it is higher than the accepted one).
  bool admit(uint64_t term, double now) {
    if (term > limit(now)) return false;
    if (term > accepted_) {
      accepted_ = term;
      t_accepted_ = now;
    }
    return true;
  }
  uint64_t accepted() const { return accepted_; }

  /// Never accepted, so "term + 1" cannot wrap.
  static constexpr uint64_t kMaxTerm = (uint64_t{1} << 62);

 private:
  TermBoundParams p_;
  uint64_t accepted_ = 0;
  double t_accepted_ = 0.0;
};

}  // namespace swarmsight
