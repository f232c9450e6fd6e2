#pragma once
// Applied anonymous detections scored against the simulator's truth. One
// tally for both loops: `simulate` scores LeaderFusion's associations in
// process, `launch` scores the leader's /swarm/associations in world_sim.
#include <cstdint>

namespace swarmsight::sim {

struct AssociationScore {
  std::int64_t applied = 0;  ///< anonymous detections whose update was applied
  std::int64_t wrong = 0;    ///< ... associated with a drone that was not the one seen (incl. false positives)
  std::int64_t false_positive_applied = 0;  ///< ... that were a trunk
  std::int64_t unassociated = 0;            ///< detections the association left unassigned

  /// One applied detection: `truth` the drone seen (-1: a trunk; another
  /// negative value: no truth known, so wrong), `target` the drone it was
  /// applied to.
  void add_applied(std::int64_t truth, std::int64_t target) {
    ++applied;
    if (truth == -1) ++false_positive_applied;
    if (truth != target) ++wrong;
  }
  double rate() const { return applied > 0 ? static_cast<double>(wrong) / static_cast<double>(applied) : 0.0; }
};

}  // namespace swarmsight::sim
