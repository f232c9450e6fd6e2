#pragma once
// Parameters of the yaw_planner component's DDS glue, besides PlannerParams
// (both are read from the component's one flat `params:` map).
#include "swarmsight/planning/planner_params.hpp"
#include "swarmsight/common/params.hpp"

namespace swarmsight::planning {

struct PlannerComponentParams {
  double period_s = 0.1;       ///< [s] planning cycle
  double state_max_age = 1.0;  ///< [s] drones whose latest state is older are left out of the cycle

  template <class V>
  void visit(V& v) {
    v("period_s", period_s, "s", "planning cycle period", params::range(0.001, 10.0));
    v("state_max_age", state_max_age, "s", "drones whose latest state is older than this are not planned for",
      params::positive());
  }
};

/// All parameters of the component (its one flat `params:` map).
struct YawPlannerComponentParams {
  PlannerParams planner;         ///< the planner
  PlannerComponentParams glue;   ///< period, state age

  template <class V>
  void visit(V& v) {
    planner.visit(v);
    glue.visit(v);
  }
};

}  // namespace swarmsight::planning
