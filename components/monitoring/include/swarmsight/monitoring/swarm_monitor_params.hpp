#pragma once
// Parameters of the swarm_monitor component, visible to tools (--list-ports,
// docs) and tests without DDS.
#include <vector>

#include "swarmsight/common/params.hpp"

namespace swarmsight::monitoring {

/// All parameters of the swarm_monitor component (its `params:` map).
struct SwarmMonitorParams {
  std::vector<int> expected_drones;  ///< ids that should be heard; empty = any
  bool include_self = false;         ///< also count this drone's own states
  double dead_after_s = 1.5;         ///< [s] silence after which a peer is lost
  double max_age_s = 2.0;            ///< [s] states older than this are stale
  double report_period_s = 0.0;      ///< [s] log the summary this often; 0 = only at shutdown

  template <class V>
  void visit(V& v) {
    v("expected_drones", expected_drones, "", "ids that should be heard (empty = any)", params::range(0, 1e9));
    v("include_self", include_self, "", "count this drone's own states");
    v("dead_after_s", dead_after_s, "s", "silence after which a peer is lost", params::positive());
    v("max_age_s", max_age_s, "s", "states older than this are stale", params::positive());
    v("report_period_s", report_period_s, "s", "summary log period (0 = off)", params::non_negative());
  }
};

}  // namespace swarmsight::monitoring
