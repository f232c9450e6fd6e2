#pragma once
// Parameters of the leader_election component, visible to tools (--list-ports,
// docs) and tests without DDS.

#include "swarmsight/common/params.hpp"

namespace swarmsight::election {

/// All parameters of the leader_election component (its `params:` map).
struct LeaderElectionParams {
  double startup_grace_s = 1.0;    ///< [s] discovery time before a drone may take over at start
  double announce_period_s = 0.5;  ///< [s] LeaderState period while leader
  double evaluate_period_s = 0.05; ///< [s] how often the rule is applied
  /// [1] and [s]: how far an announced term may be ahead (common/term_bound.hpp).
  double term_slack = 16.0;
  double min_election_interval_s = 1.0;

  template <class V>
  void visit(V& v) {
    v("startup_grace_s", startup_grace_s, "s", "discovery time before taking over at start", params::range(0, 60));
    v("announce_period_s", announce_period_s, "s", "LeaderState period while leader", params::range(0.01, 60));
    v("evaluate_period_s", evaluate_period_s, "s", "how often the rule is applied", params::range(0.005, 10));
    v("term_slack", term_slack, "1", "terms an announcement may be ahead of the highest accepted one at once",
      params::range(1, 1e6));
    v("min_election_interval_s", min_election_interval_s, "s",
      "shortest time between two honest elections: a term may grow by one per this much time (0: unbounded)",
      params::range(0, 3600));
  }
};

}  // namespace swarmsight::election
