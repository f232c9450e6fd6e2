// Targets on the full line4 flight (100 m), default seed and 5 others, through
// the same runner `swarmsight experiment seeds` uses. Issue 6 (ideal model):
//   active final paper-RPE >= 65% lower than vio on every seed, lower than
//   passive, per-drone RMSE lower than vio for >= 3 of 4 drones, no collisions.
// Issue 14 (realistic default): see the second test.
// The 20-seed means are measured by `swarmsight experiment seeds --seeds 20`
// and reported in docs/experiments.md (80 flights: too long for this test).
#include <gtest/gtest.h>

#include "swarmsight/experiments/experiments.hpp"

using namespace swarmsight;

// The issue 6 targets were set and met for the ideal sensor model; this test
// keeps guarding that model. The realistic default is guarded against the
// issue 14 targets below on the same six seeds; the 20-seed numbers are in
// docs/experiments.md.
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

// Issue 14 targets with the realistic default (anonymous detections, the
// detector's noise model, each drone's own 5 m map, safety on the estimate),
// met since the executor's forward view (issue 14 item 6): per seed active
// >= 65% below vio and below passive, active/omni flight-mean RPE <= 1.5,
// wrong associations <= 1%, no collision, and never a tick at which a drone
// could not brake inside its own map.
TEST(Line4Targets, ActiveMethodOnSixSeedsWithTheRealisticModel) {
  sim::Scenario s = sim::load_scenario_file(std::string(SWARMSIGHT_SOURCE_DIR) + "/config/scenarios/line4.yaml");
  ASSERT_EQ(s.header.fidelity, "realistic");
  ASSERT_EQ(s.flight.distance, 100.0);
  const experiments::SeedStudy st =
      experiments::run_seeds(s, {1, 2, 3, 4, 5, 6}, 0.0, true, 0.0, [](const std::string&) {});
  for (const auto& r : st.runs) {
    SCOPED_TRACE("seed " + std::to_string(r.seed));
    EXPECT_GE(r.reduction(), 0.65) << "vio " << r.rpe_vio << " m, active " << r.rpe_active << " m";
    EXPECT_LT(r.rpe_active, r.rpe_passive);
    EXPECT_LE(r.mean_rpe_active, 1.5 * r.mean_rpe_omni);
    EXPECT_LE(r.association_error_active, 0.01);
    EXPECT_EQ(r.collisions_active, 0);
    EXPECT_EQ(r.cannot_stop_ticks_active, 0);
    EXPECT_GT(r.tasks_completed, r.tasks_rejected_safety);
  }
  EXPECT_GE(st.mean_reduction(), 0.75);
}
