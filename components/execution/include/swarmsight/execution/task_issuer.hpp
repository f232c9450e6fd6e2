#pragma once
// Who may give this drone an observation task (docs/security.md, section 4).
// Pure logic, no DDS: the observation_executor component calls it for every
// task addressed to this drone, after the sender binding (bind_senders) and
// before the task reaches the state machine (ObservationExecutor::receive).
//
// With a leader_election in the container (its ElectedLeader on the
// blackboard), a task counts only if its leader_id and leader_term are the
// leader and term that election follows. Without that check any drone with
// valid credentials (an insider announcing "leader 5") could turn every
// honest camera where it liked: the executors took its tasks (the hostile-peer
// test, docs/reliability.md). The localization corrector applies the same
// rule to drift estimates. Without a leader_election (a container that only executes, e.g.
// a bench setup or tests/security), every issuer is accepted, as before.
//
// The term must be equal, not just not newer: a task of an older term from
// the same drone was planned before the current election and may rest on a
// stale filter; a newer term is one the election has not accepted (forged, or
// the new leader's first tasks arriving a moment before its LeaderState: they
// are refused and counted, and the planner's next round is accepted).
#include <cstdint>
#include <optional>

namespace swarmsight::execution {

enum class IssuerVerdict {
  kAccepted,
  kNoElectedLeader,   ///< the election follows no leader yet (start-up, or every leader gone)
  kNotElectedLeader,  ///< leader_id is not the drone the election follows
  kTermMismatch,      ///< the elected leader's id, but another term
};

/// The drop reason counted on /swarm/status for a refused task ("" when accepted).
inline const char* drop_reason(IssuerVerdict v) {
  switch (v) {
    case IssuerVerdict::kAccepted:
      return "";
    case IssuerVerdict::kNoElectedLeader:
      return "task_no_elected_leader";
    case IssuerVerdict::kNotElectedLeader:
      return "task_not_from_elected_leader";
    case IssuerVerdict::kTermMismatch:
      return "task_term_mismatch";
  }
  return "task_issuer_unknown";
}

/// What the container's leader_election follows (a copy taken under its lock).
struct ElectedView {
  std::optional<std::uint32_t> leader_id;  ///< nullopt: no leader known
  std::uint64_t term = 0;
};

/// `elected` is nullopt when the container has no leader_election: then any
/// issuer is accepted (nothing to compare with).
inline IssuerVerdict judge_task_issuer(const std::optional<ElectedView>& elected, std::uint32_t leader_id,
                                       std::uint64_t leader_term) {
  if (!elected) return IssuerVerdict::kAccepted;
  if (!elected->leader_id) return IssuerVerdict::kNoElectedLeader;
  if (*elected->leader_id != leader_id) return IssuerVerdict::kNotElectedLeader;
  if (elected->term != leader_term) return IssuerVerdict::kTermMismatch;
  return IssuerVerdict::kAccepted;
}

}  // namespace swarmsight::execution
