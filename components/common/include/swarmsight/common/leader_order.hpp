#pragma once
// Which of two messages of the leader role is the newer one (drift estimates,
// filter snapshots). Pure logic.
//
// A term alone does not name one leadership. Two drones that do not see each
// other yet (a start-up before discovery is complete, or the two sides of a
// partition) each elect themselves with the same term, max seen + 1; when
// they meet, the election keeps the lower id (election.hpp, rule 3). So a
// message is stamped (term, leader, seq), and:
//
//  * a higher term is newer, a lower one older;
//  * within one leader, a higher seq is newer (seq restarts with every
//    leader: it is that leader's counter);
//  * two leaders of one term: the one this container's election follows is
//    newer, whatever its seq; with no election to ask (a component alone),
//    the lower id, as rule 3.
//
// Ordering by (term, seq) alone, a corrector that had taken drone_2's term-1
// seq 40 refused the term-1 estimates of drone_0, which won the election, as
// "older" until drone_0's seq passed 40 (the soak test saw it at start-up).
#include <cstdint>
#include <optional>

namespace swarmsight {

struct LeaderStamp {
  uint64_t term = 0;
  uint32_t leader_id = 0;
  uint64_t seq = 0;
};

enum class LeaderOrder {
  kNewer,
  kOlderTerm,    ///< a lower term
  kOlderSeq,     ///< the same leader and term, not a higher seq (a repeat or reordered)
  kLosingLeader  ///< the same term from another leader, not the one followed (or the higher id)
};

/// Where `m` stands against `current`, the newest accepted so far.
/// `followed`: the leader this container's election follows, if it has one.
inline LeaderOrder order_leader_message(const LeaderStamp& m, const LeaderStamp& current,
                                        std::optional<uint32_t> followed) {
  if (m.term != current.term) return m.term > current.term ? LeaderOrder::kNewer : LeaderOrder::kOlderTerm;
  if (m.leader_id == current.leader_id) return m.seq > current.seq ? LeaderOrder::kNewer : LeaderOrder::kOlderSeq;
  const bool wins = followed ? *followed == m.leader_id : m.leader_id < current.leader_id;
  return wins ? LeaderOrder::kNewer : LeaderOrder::kLosingLeader;
}

}  // namespace swarmsight
