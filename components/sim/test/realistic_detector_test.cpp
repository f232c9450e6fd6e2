// The realistic detector (issue 14): range-dependent, correlated, biased
// noise; misses at the image edge, at random and behind other drones;
// false positives on trunks; the omnidirectional upper bound.
#include "swarmsight/sim/realistic_detector.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "swarmsight/common/angles.hpp"

namespace swarmsight::sim {
namespace {

CameraTruth view_along_x(const Forest* forest = nullptr) {
  CameraTruth v;
  v.observer.drone = 0;
  v.observer.p_WB = {0.0, 0.0, 1.5};
  v.observer.yaw = 0.0;
  v.observer.q_WB = quaternion_from_yaw(0.0);
  v.forest = forest;
  return v;
}

DronePose drone_at(int id, double x, double y, double z = 1.5) {
  DronePose p;
  p.drone = id;
  p.p_WB = {x, y, z};
  p.q_WB = quaternion_from_yaw(0.0);
  return p;
}

RealismParams noiseless() {
  RealismParams r;
  r.sigma_depth_at_ref = r.sigma_lateral_at_ref = r.sigma_min = 0.0;
  r.miss_probability = 0.0;
  r.false_positive_rate = 0.0;
  return r;
}

TEST(RealisticDetector, DepthSigmaIsPointThreeMetresAtThreeMetresAndGrowsWithRangeSquared) {
  RealisticDetector sut(DetectionParams{}, RealismParams{}, 1);
  EXPECT_NEAR(sut.sigmas(3.0).second, 0.30, 1e-12);
  EXPECT_NEAR(sut.sigmas(3.0).first, 0.10, 1e-12);
  EXPECT_NEAR(sut.sigmas(1.5).second, 0.075, 1e-12);
  EXPECT_NEAR(sut.sigmas(0.3).second, 0.03, 1e-12);  // the floor
  // Nominal covariance: depth along the line of sight, lateral across it.
  const Eigen::Matrix3d N = sut.nominal_covariance({3.0, 0.0, 0.0});
  EXPECT_NEAR(N(0, 0), 0.09, 1e-12);
  EXPECT_NEAR(N(1, 1), 0.01, 1e-12);
  EXPECT_NEAR(N(2, 2), 0.01, 1e-12);
}

TEST(RealisticDetector, SurfaceBiasPullsTheDetectionTowardTheCameraByItsViewingDirection) {
  RealisticDetector sut(DetectionParams{}, noiseless(), 1);
  CameraTruth v = view_along_x();
  v.others = {drone_at(1, 2.0, 0.0)};
  const auto level = sut.detect(v);
  ASSERT_EQ(level.size(), 1u);
  EXPECT_EQ(level[0].truth_id, 1);
  EXPECT_NEAR(level[0].p_OT_O.x(), 2.0 - 0.67 * 0.15, 1e-12);  // seen from the side: the 0.15 m semi-axis
  EXPECT_NEAR(level[0].p_OT_O.y(), 0.0, 1e-12);
  // Seen from above-ish (elevation 26.6 deg), the flat 0.05 m semi-axis shortens the centre-to-surface distance.
  v.others = {drone_at(1, 2.0, 0.0, 2.5)};
  const auto above = sut.detect(v);
  ASSERT_EQ(above.size(), 1u);
  const double bias = std::sqrt(5.0) - above[0].p_OT_O.norm();
  EXPECT_GT(bias, 0.0);
  EXPECT_LT(bias, 0.67 * 0.15 - 0.01);
}

TEST(RealisticDetector, NoiseIsCorrelatedOverFramesWithItsTimeConstant) {
  auto lag1 = [](double tau) {
    RealismParams rp = noiseless();
    rp.sigma_depth_at_ref = 0.3;
    rp.surface_bias_fraction = 0.0;
    rp.noise_time_constant = tau;
    RealisticDetector sut(DetectionParams{}, rp, 5);
    CameraTruth v = view_along_x();
    v.others = {drone_at(1, 3.0, 0.0)};
    std::vector<double> e;
    for (int k = 0; k < 20000; ++k) {
      v.t = k / 15.0;
      const auto d = sut.detect(v);
      e.push_back(d.at(0).p_OT_O.x() - 3.0);
    }
    double c0 = 0.0, c1 = 0.0;
    for (std::size_t k = 0; k + 1 < e.size(); ++k) {
      c0 += e[k] * e[k];
      c1 += e[k] * e[k + 1];
    }
    return std::pair{c1 / c0, std::sqrt(c0 / static_cast<double>(e.size()))};
  };
  const auto [rho, sd] = lag1(0.5);
  EXPECT_NEAR(rho, std::exp(-1.0 / 15.0 / 0.5), 0.02);
  EXPECT_NEAR(sd, 0.3, 0.02);  // the AR(1) keeps the stationary std
  EXPECT_NEAR(lag1(0.0).first, 0.0, 0.03);
}

TEST(RealisticDetector, CutSilhouettesDronesBetweenAndRandomMissesAreMissed) {
  RealisticDetector sut(DetectionParams{}, noiseless(), 1);
  CameraTruth v = view_along_x();
  // Centre 39 deg off axis (FoV half 40 deg): inside the image, silhouette cut.
  v.others = {drone_at(1, 2.0 * std::cos(39.0 * kPi / 180), 2.0 * std::sin(39.0 * kPi / 180))};
  EXPECT_TRUE(sut.detect(v).empty());
  EXPECT_EQ(sut.counters().missed_edge, 1);
  // Drone 2 sits on the line of sight to drone 1.
  v.others = {drone_at(1, 3.0, 0.0), drone_at(2, 1.5, 0.05)};
  const auto d = sut.detect(v);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].truth_id, 2);
  EXPECT_EQ(sut.counters().occluded_by_drone, 1);

  RealismParams rp = noiseless();
  rp.miss_probability = 0.3;
  RealisticDetector lossy(DetectionParams{}, rp, 3);
  v.others = {drone_at(1, 2.0, 0.0)};
  int seen = 0;
  for (int k = 0; k < 5000; ++k) seen += static_cast<int>(lossy.detect(v).size());
  EXPECT_NEAR(seen / 5000.0, 0.7, 0.03);
  EXPECT_EQ(lossy.counters().missed_random, 5000 - seen);
}

TEST(RealisticDetector, OmniSeesBehindButNotBeyondRangeOrThroughTrunks) {
  const Forest forest({Tree{-1.0, 1.0, 0.2, 6.0}});
  RealisticDetector sut(DetectionParams{}, noiseless(), 1);
  CameraTruth v = view_along_x(&forest);
  v.others = {drone_at(1, -2.0, 0.0), drone_at(2, 0.0, 3.5), drone_at(3, -2.0, 2.0)};
  EXPECT_TRUE(sut.detect(v, /*omni*/ false).empty());
  const auto d = sut.detect(v, /*omni*/ true);
  ASSERT_EQ(d.size(), 1u);  // 2 is out of range, 3 is behind the trunk
  EXPECT_EQ(d[0].truth_id, 1);
  EXPECT_EQ(sut.counters().occluded_by_tree, 1);
}

TEST(RealisticDetector, TrunksInViewGiveFalsePositivesAtTheirNearSurface) {
  const Forest forest({Tree{2.0, 0.0, 0.2, 6.0}, Tree{-2.0, 0.0, 0.2, 6.0}});
  RealismParams rp = noiseless();
  rp.false_positive_rate = 1.0;
  RealisticDetector sut(DetectionParams{}, rp, 1);
  const auto d = sut.detect(view_along_x(&forest));
  ASSERT_EQ(d.size(), 1u);  // the trunk behind is not in view
  EXPECT_EQ(d[0].truth_id, -1);
  EXPECT_NEAR(d[0].p_OT_O.x(), 1.8, 1e-12);
  EXPECT_EQ(sut.counters().false_positives, 1);
}

TEST(RealisticDetector, DelayIsTheMeanWithJitterAndNeverNegative) {
  RealismParams rp;
  rp.delay_mean = 0.08;
  rp.delay_jitter = 0.03;
  RealisticDetector sut(DetectionParams{}, rp, 9);
  double sum = 0.0, sq = 0.0, lo = 1.0;
  for (int k = 0; k < 20000; ++k) {
    const double d = sut.draw_delay();
    sum += d;
    sq += d * d;
    lo = std::min(lo, d);
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_NEAR(sum / 20000, 0.08, 0.002);
  EXPECT_NEAR(std::sqrt(sq / 20000 - (sum / 20000) * (sum / 20000)), 0.03, 0.002);
}

TEST(VioDrift, TurnDriftAddsAlongAFixedHorizontalDirection) {
  VioDrift sut(VioParams{}, 4);
  const Eigen::Vector3d before = sut.drift();
  sut.add_turn_drift(0.01 * kPi);
  EXPECT_NEAR((sut.drift() - before).norm(), 0.01 * kPi, 1e-12);
  EXPECT_NEAR(sut.turn_direction().z(), 0.0, 1e-15);
  EXPECT_NEAR(sut.turn_direction().norm(), 1.0, 1e-12);
}

}  // namespace
}  // namespace swarmsight::sim
