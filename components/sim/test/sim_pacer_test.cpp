#include "swarmsight/sim/sim_pacer.hpp"

#include <vector>

#include <gtest/gtest.h>

namespace swarmsight::sim {
namespace {

std::vector<double> ticks_due(SimPacer& p, double w) {
  std::vector<double> out;
  for (double t = p.next_preflight_tick(w); t >= 0.0; t = p.next_preflight_tick(w)) out.push_back(t);
  return out;
}

TEST(SimPacer, PreflightTicksOnTheGridAtSpeed) {
  SimPacer sut(/*speed=*/2.0, /*max_step=*/0.05, /*tick=*/0.005);
  EXPECT_TRUE(ticks_due(sut, 10.0).empty());  // not started
  sut.start_preflight(10.0);
  sut.start_preflight(11.0);  // idempotent: the first start counts
  EXPECT_TRUE(ticks_due(sut, 10.0).empty());
  const auto t = ticks_due(sut, 10.01);  // 0.02 s of sim time due
  ASSERT_EQ(t.size(), 4u);
  EXPECT_DOUBLE_EQ(t.front(), 0.005);
  EXPECT_DOUBLE_EQ(t.back(), 0.02);
  EXPECT_DOUBLE_EQ(sut.preflight_time(), 0.02);
}

TEST(SimPacer, AStalledPreflightAdvancesAtMostMaxStepPerCall) {
  SimPacer sut(1.0, 0.05, 0.005);
  sut.start_preflight(0.0);
  EXPECT_EQ(ticks_due(sut, 10.0).size(), 10u);  // 10 s due, 0.05 s allowed
  EXPECT_NEAR(sut.preflight_time(), 0.05, 1e-12);
  EXPECT_EQ(ticks_due(sut, 10.0).size(), 10u);
  EXPECT_NEAR(sut.preflight_time(), 0.10, 1e-12);
}

TEST(SimPacer, ABehindFlightScheduleSlips) {
  SimPacer sut(4.0, 0.05, 0.005);
  sut.start_flight(100.0);
  EXPECT_NEAR(sut.flight_due(100.01, 0.0), 0.04, 1e-9);
  // 1 s of wall later only 0.04 s were done: at most 0.05 s more, and the
  // schedule slips so the next call does not try to catch up.
  EXPECT_NEAR(sut.flight_due(101.01, 0.04), 0.09, 1e-9);
  EXPECT_NEAR(sut.flight_due(101.02, 0.09), 0.13, 1e-9);
}

TEST(SimPacer, DrainRunsOnAtSpeedUpToItsLength) {
  SimPacer sut(4.0, 0.05, 0.005);
  EXPECT_NEAR(sut.drain_time(10.1, 10.0, 30.0, 1.5), 30.4, 1e-9);
  EXPECT_DOUBLE_EQ(sut.drain_time(20.0, 10.0, 30.0, 1.5), 31.5);
}

}  // namespace
}  // namespace swarmsight::sim
