#include "swarmsight/sim/metrics.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace swarmsight::sim {
namespace {

using V = Eigen::Vector3d;

// Three drones; estimate errors e0 = 0, e1 = (3, 4, 0), e2 = (0, 0, 1).
// Pair terms |(x_i - x_j) - (x̂_i - x̂_j)| = |e_j - e_i|:
//   (0,1): 5, (0,2): 1, (1,2): |(-3, -4, 1)| = sqrt(26).
// Paper RPE (ordered pairs) = 2 (6 + sqrt 26); mean per pair = (6 + sqrt 26) / 3.
const Positions kX{V(0, 0, 0), V(2, 0, 0), V(0, 2, 0)};
const Positions kXHat{V(0, 0, 0), V(5, 4, 0), V(0, 2, 1)};

TEST(Metrics, PaperRpeOfThreeDronesMatchesTheHandComputation) {
  EXPECT_NEAR(rpe_paper(kX, kXHat), 2.0 * (6.0 + std::sqrt(26.0)), 1e-12);
}

TEST(Metrics, PairMeanRpeOfThreeDronesMatchesTheHandComputation) {
  EXPECT_NEAR(rpe_pair_mean(kX, kXHat), (6.0 + std::sqrt(26.0)) / 3.0, 1e-12);
}

TEST(Metrics, RpeIgnoresAnErrorCommonToAllDrones) {
  Positions shifted = kX;
  for (auto& p : shifted) p += V(10.0, -3.0, 2.0);
  EXPECT_NEAR(rpe_paper(kX, shifted), 0.0, 1e-12);
}

TEST(Metrics, FormationErrorIsZeroForTheShapeAnywhereAndHandValueOtherwise) {
  const Positions offsets{V(0, 1, 0), V(0, -1, 0)};
  EXPECT_NEAR(formation_error({V(50, 1, 2), V(50, -1, 2)}, offsets), 0.0, 1e-12);
  // Pushed 1 m apart each: centroid unchanged, each 1 m off its slot.
  EXPECT_NEAR(formation_error({V(0, 2, 0), V(0, -2, 0)}, offsets), 1.0, 1e-12);
}

TEST(Metrics, MinSeparationIsTheClosestPair) {
  EXPECT_NEAR(min_separation(kX), 2.0, 1e-12);
  EXPECT_TRUE(std::isinf(min_separation({V(0, 0, 0)})));
}

TEST(MetricsAccumulator, GivesPerDroneRmseOverTime) {
  MetricsAccumulator sut({V(0, 0, 0), V(0, 2, 0)}, 0.5, 0.15, nullptr);
  sut.add(0.0, {V(0, 0, 0), V(0, 2, 0)}, {V(3, 0, 0), V(0, 2, 0)});
  sut.add(0.1, {V(1, 0, 0), V(1, 2, 0)}, {V(1, 4, 0), V(1, 2, 1)});
  const auto m = sut.summary();
  EXPECT_NEAR(m.rmse_m[0], std::sqrt((9.0 + 16.0) / 2.0), 1e-12);
  EXPECT_NEAR(m.rmse_m[1], std::sqrt(0.5), 1e-12);
  EXPECT_EQ(m.samples, 2u);
  EXPECT_NEAR(m.duration_s, 0.1, 1e-12);
  EXPECT_NEAR(m.path_length_m[0], 1.0, 1e-12);
}

TEST(MetricsAccumulator, KeepsFinalAndMeanRpe) {
  MetricsAccumulator sut({V(0, 0, 0), V(0, 2, 0), V(2, 0, 0)}, 0.5, 0.15, nullptr);
  sut.add(1.0, kX, kX);       // RPE 0
  sut.add(2.0, kX, kXHat);    // RPE 2 (6 + sqrt 26)
  const auto m = sut.summary();
  const double rpe = 2.0 * (6.0 + std::sqrt(26.0));
  EXPECT_NEAR(m.rpe_paper_final, rpe, 1e-12);
  EXPECT_NEAR(m.rpe_paper_mean, 0.5 * rpe, 1e-12);
  EXPECT_NEAR(m.rpe_pair_mean_final, rpe / 6.0, 1e-12);
  ASSERT_EQ(sut.rpe_series().size(), 2u);
  EXPECT_DOUBLE_EQ(sut.rpe_series()[1].t, 2.0);
  ASSERT_EQ(sut.tracks().size(), 3u);
  EXPECT_EQ(sut.tracks()[1][1].p_est, kXHat[1]);
}

TEST(MetricsAccumulator, CountsADroneDroneCollisionOncePerApproach) {
  MetricsAccumulator sut({V(0, 0, 0), V(0, 2, 0)}, 0.5, 0.15, nullptr);
  double t = 0.0;
  auto add_gap = [&](double gap) { sut.add(t += 0.1, {V(0, 0, 0), V(0, gap, 0)}, {V(0, 0, 0), V(0, gap, 0)}); };
  add_gap(2.0);
  add_gap(0.4);  // enters: 1
  add_gap(0.3);  // still inside: no new event
  add_gap(1.0);
  add_gap(0.2);  // enters again: 2
  const auto m = sut.summary();
  EXPECT_EQ(m.collisions_drone_drone, 2);
  EXPECT_NEAR(m.min_separation_m, 0.2, 1e-12);
  EXPECT_EQ(m.collisions(), 2);
}

TEST(MetricsAccumulator, CountsContactWithATree) {
  const Forest forest({Tree{5.0, 0.0, 0.2, 6.0}});
  MetricsAccumulator sut({V(0, 0, 0)}, 0.5, 0.15, &forest);
  sut.add(0.0, {V(4.0, 0.0, 1.0)}, {V(4.0, 0.0, 1.0)});
  sut.add(0.1, {V(4.7, 0.0, 1.0)}, {V(4.7, 0.0, 1.0)});  // 0.3 m from the axis < 0.35
  sut.add(0.2, {V(4.8, 0.0, 1.0)}, {V(4.8, 0.0, 1.0)});
  EXPECT_EQ(sut.summary().collisions_drone_tree, 1);
}

TEST(MetricsAccumulator, DropsAndCountsBadSamples) {
  MetricsAccumulator sut({V(0, 0, 0), V(0, 2, 0)}, 0.5, 0.15, nullptr);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(sut.add(0.0, {V(0, 0, 0)}, {V(0, 0, 0)}), AddResult::kWrongSize);
  EXPECT_EQ(sut.add(0.0, {V(0, 0, 0), V(nan, 0, 0)}, {V(0, 0, 0), V(0, 0, 0)}), AddResult::kNotFinite);
  EXPECT_EQ(sut.add(1.0, {V(0, 0, 0), V(0, 2, 0)}, {V(0, 0, 0), V(0, 2, 0)}), AddResult::kOk);
  EXPECT_EQ(sut.add(1.0, {V(0, 0, 0), V(0, 2, 0)}, {V(0, 0, 0), V(0, 2, 0)}), AddResult::kTimeNotIncreasing);
  EXPECT_EQ(sut.counters().wrong_size, 1u);
  EXPECT_EQ(sut.counters().not_finite, 1u);
  EXPECT_EQ(sut.counters().time_not_increasing, 1u);
  EXPECT_EQ(sut.summary().samples, 1u);
}

}  // namespace
}  // namespace swarmsight::sim
