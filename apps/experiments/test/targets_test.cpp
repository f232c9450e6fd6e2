// Issue 6 targets on the full line4 flight (100 m), default seed and 5 others,
// through the same runner `swarmsight experiment seeds` uses:
//   active final paper-RPE >= 65% lower than vio on every seed, lower than
//   passive, per-drone RMSE lower than vio for >= 3 of 4 drones, no collisions.
// The 20-seed mean target (>= 80%) is measured by
// `swarmsight experiment seeds --seeds 20` and reported in docs/experiments.md
// (60 flights: too long for the default test run).
#include <gtest/gtest.h>

#include "swarmsight/experiments/experiments.hpp"

using namespace swarmsight;

// The issue 6 targets were set and met for the ideal sensor model; this test
// keeps guarding that model. The realistic default (issue 14) is measured
// against the issue 14 targets in docs/experiments.md, met or not.
TEST(Line4Targets, ActiveMethodOnSixSeedsWithTheIdealModel) {
  sim::Scenario s = sim::load_scenario_file(std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/line4.yaml");
  s.header.fidelity = "ideal";
  ASSERT_EQ(s.flight.distance, 100.0);
  const experiments::SeedStudy st =
      experiments::run_seeds(s, {1, 2, 3, 4, 5, 6}, 0.0, true, 0.0, [](const std::string&) {});
  for (const auto& r : st.runs) {
    SCOPED_TRACE("seed " + std::to_string(r.seed));
    EXPECT_GE(r.reduction(), 0.65) << "vio " << r.rpe_vio << " m, active " << r.rpe_active << " m";
    EXPECT_LT(r.rpe_active, r.rpe_passive);
    EXPECT_GE(r.drones_improved(), 3);
    EXPECT_EQ(r.collisions_active, 0);
    EXPECT_GT(r.tasks_completed, 0);
  }
  EXPECT_GE(st.mean_reduction(), 0.80);
}
