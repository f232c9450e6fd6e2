#pragma once
// Leader election over DDS discovery (pure logic, time passed in).
//
// Who may lead: drones that announce can_lead=1 in USER_DATA (and this drone
// if it may). The rule, applied on every drone with what it sees:
//
//  1. Sticky leader: while a leader is alive (its participant is discovered and
//     it announces LeaderState), everybody follows it, even if a drone with a
//     lower id joins later. A restarted drone therefore rejoins as a follower
//     and never resets the others.
//  2. No live leader: the live candidate with the lowest drone id takes over,
//     with term = (highest term ever seen) + 1. Terms only grow.
//  3. Two leaders (a partition healed): the one with the higher term stays;
//     equal terms: the lower id stays. The other steps down and follows, and
//     the survivor keeps its own filter state (adopt, not merge: the filter
//     rows of the drones the other side observed during the split keep the
//     survivor's older estimate plus propagated uncertainty, which stays
//     consistent; measurements fused only by the stepped-down side are lost).
//  4. At start a drone waits `startup_grace_s` for discovery before it may take
//     over, so a swarm starting together elects one leader, not each itself.
//     The grace runs from `start_time`, or, when that is NaN (a simulated
//     clock that has not started yet), from the first start_grace() call: a
//     drone whose first /clock says 2.6 s has not had 2.6 s of discovery.
//  5. A term too far ahead of the highest one accepted (TermBound: each
//     election adds one, and elections are at least min_election_interval_s
//     apart) is refused and counted: a forged term of 2⁶³ cannot capture the
//     swarm or make "term + 1" wrap (docs/security.md).
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "swarmsight/common/term_bound.hpp"

namespace swarmsight::election {

struct Peer {
  uint32_t drone_id = 0;
  bool can_lead = false;
};

struct Decision {
  bool is_leader = false;
  std::optional<uint32_t> leader_id;  ///< nullopt: no leader known
  uint64_t term = 0;
};

class Election {
 public:
  Election(uint32_t self_id, bool self_can_lead, double start_time, double startup_grace_s, TermBoundParams bound = {})
      : self_(self_id),
        self_can_lead_(self_can_lead),
        start_(start_time),
        grace_(startup_grace_s),
        bound_(bound, std::isnan(start_time) ? 0.0 : start_time) {}

  /// Starts the start-up grace at `now` if it has not started (rule 4);
  /// until then this drone may follow but never takes over.
  void start_grace(double now) {
    if (std::isnan(start_)) start_ = now;
  }
  bool grace_started() const { return !std::isnan(start_); }

  void peer_up(const std::string& key, Peer p) { peers_[key] = p; }
  void peer_down(const std::string& key) { peers_.erase(key); }

  /// A LeaderState heard from the network (not our own) at `now`. False (and
  /// counted in terms_refused) if its term is beyond TermBound's limit.
  bool on_announcement(uint32_t leader_id, uint64_t term, double now);
  /// As above at the start time (tests of the rule without the clock).
  bool on_announcement(uint32_t leader_id, uint64_t term) { return on_announcement(leader_id, term, start_); }
  uint64_t terms_refused() const { return terms_refused_; }
  /// The highest term an announcement may carry at `now`.
  uint64_t term_limit(double now) const { return bound_.limit(now); }

  /// Applies the rule; call periodically and after every event.
  Decision evaluate(double now);

  const Decision& current() const { return current_; }
  uint64_t max_term_seen() const { return max_term_; }
  std::vector<uint32_t> live_members() const;
  uint64_t changes() const { return changes_; }

 private:
  bool alive(uint32_t id) const;

  uint32_t self_;
  bool self_can_lead_;
  double start_;
  double grace_;
  std::map<std::string, Peer> peers_;
  /// Latest announcement per announcing leader id: its term.
  std::map<uint32_t, uint64_t> announced_;
  uint64_t max_term_ = 0;
  TermBound bound_;
  uint64_t terms_refused_ = 0;
  Decision current_;
  uint64_t changes_ = 0;
};

}  // namespace swarmsight::election
