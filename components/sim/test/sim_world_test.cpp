#include "swarmsight/sim/sim_world.hpp"

#include <cmath>
#include <limits>
#include <memory>

#include <gtest/gtest.h>

#include "swarmsight/common/angles.hpp"
#include "test_util.hpp"

namespace swarmsight::sim {
namespace {

using testing::small_scenario;

TEST(SimWorld, StartsEveryDroneAtItsSlotWithZeroDrift) {
  const SimWorld sut(small_scenario(4));
  ASSERT_EQ(sut.num_drones(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_TRUE((sut.truth(i).p_WB - sut.controller().slot(i, sut.reference())).isZero());
    EXPECT_TRUE((sut.latest_vio(i).p_W - sut.truth(i).p_WB).isZero());
  }
  EXPECT_DOUBLE_EQ(sut.truth(0).p_WB.y() - sut.truth(1).p_WB.y(), 2.0);
}

TEST(SimWorld, ProducesVioSamplesAtTheConfiguredRate) {
  SimWorld sut(small_scenario(3));
  sut.step(1.0);
  ASSERT_EQ(sut.vio_samples().size(), 3u * 200u);
  EXPECT_NEAR(sut.time(), 1.0, 1e-12);
  EXPECT_NEAR(sut.vio_samples()[0].t, 0.005, 1e-12);
  EXPECT_EQ(sut.vio_samples()[1].drone, 1);
  EXPECT_NEAR(sut.vio_samples()[3].t - sut.vio_samples()[0].t, 0.005, 1e-12);
  EXPECT_NEAR(sut.vio_samples().back().t, 1.0, 1e-12);
}

TEST(SimWorld, StepSizeDoesNotChangeTheFlight) {
  SimWorld a(small_scenario(4)), b(small_scenario(4));
  a.step(2.0);
  for (int k = 0; k < 20; ++k) b.step(0.1);
  EXPECT_EQ(a.ticks(), b.ticks());
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(a.truth(i).p_WB, b.truth(i).p_WB);
    EXPECT_EQ(a.latest_vio(i).p_W, b.latest_vio(i).p_W);
  }
}

TEST(SimWorld, IsBitIdenticalForTheSameSeed) {
  Scenario s = load_scenario_file(testing::scenario_path("line4"));
  SimWorld a(s), b(s);
  a.step(5.0);
  b.step(5.0);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(a.truth(i).p_WB, b.truth(i).p_WB);
    EXPECT_EQ(a.true_drift(i), b.true_drift(i));
  }
  s.header.seed = 2;
  SimWorld c(s);
  c.step(5.0);
  EXPECT_NE(a.true_drift(0), c.true_drift(0));
  EXPECT_NE(a.forest().trees()[0].x, c.forest().trees()[0].x);
}

TEST(SimWorld, FliesTheCorridorWithinTheVehicleLimits) {
  const Scenario s = load_scenario_file(testing::scenario_path("line4"));
  SimWorld sut(s);
  std::vector<DroneTruth> prev;
  for (std::size_t i = 0; i < 4; ++i) prev.push_back(sut.truth(i));
  const double dt = sut.tick_period();
  // Turn drone 1 back and forth to exercise the yaw limit.
  for (int k = 0; k < 4000; ++k) {  // 20 s
    if (k % 600 == 0) sut.set_yaw_setpoint(1, (k / 600) % 2 ? 0.0 : 2.5);
    sut.step(dt);
    for (std::size_t i = 0; i < 4; ++i) {
      const auto& t = sut.truth(i);
      ASSERT_LE(t.v_W.norm(), s.flight.max_speed + 1e-9);
      ASSERT_LE((t.v_W - prev[i].v_W).norm() / dt, s.flight.max_accel + 1e-6);
      ASSERT_LE(std::abs(angle_diff(t.yaw, prev[i].yaw)) / dt, s.flight.max_yaw_rate + 1e-9);
      prev[i] = t;
    }
  }
  EXPECT_NEAR(sut.truth(0).v_W.x(), 1.0, 0.1);  // cruising
  EXPECT_GT(sut.reference().s, 15.0);
}

TEST(SimWorld, ControllerFliesOnTheCorrectedEstimate) {
  SimWorld sut(small_scenario(2));
  // Tell drone 0 (wrongly) that its VIO reads 1 m too far left: it believes
  // it is 1 m right of its slot and truly moves ~1 m left (the formation breaks).
  ASSERT_EQ(sut.set_drift_estimate(0, {0.0, 1.0, 0.0}), InputResult::kOk);
  const double y_slot = sut.controller().slot(0, sut.reference()).y();
  sut.step(10.0);
  EXPECT_NEAR(sut.truth(0).p_WB.y(), y_slot + 1.0 - sut.true_drift(0).y(), 0.05);
  EXPECT_NEAR(sut.estimated_position(0).y(), y_slot, 0.05);
}

TEST(SimWorld, PerfectEstimateKeepsTheTrueFormation) {
  SimWorld sut(small_scenario(4));
  SimWorld vio_only(small_scenario(4));
  for (int k = 0; k < 600; ++k) {  // 60 s, ~55 m
    for (int i = 0; i < 4; ++i) sut.set_drift_estimate(i, sut.true_drift(static_cast<std::size_t>(i)));
    sut.step(0.1);
    vio_only.step(0.1);
  }
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector3d slot = sut.controller().slot(i, sut.reference());
    EXPECT_LT((sut.truth(i).p_WB - slot).norm(), 0.1) << "drone " << i;
  }
  // Without correction the true formation is off by the drift.
  double worst = 0.0;
  for (std::size_t i = 0; i < 4; ++i)
    worst = std::max(worst, (vio_only.truth(i).p_WB - vio_only.controller().slot(i, vio_only.reference())).norm());
  EXPECT_GT(worst, 0.2);
}

Scenario one_tree_ahead(double avoid_gain) {
  // One drone at y = 0 and one trunk in the lane right ahead of it.
  return load_scenario(YAML::Load("{drones: 1, seed: 3, flight: {tree_avoid_gain: " + std::to_string(avoid_gain) +
                                  ", distance: 20}, forest: {trees: 1, lane_trees: 1, lane_half_width: 0.05, "
                                  "x_min: 8, length: 0.01}}"),
                       "<test>");
}

bool touches_tree_during_flight(SimWorld& sut, double* x_end) {
  bool touched = false;
  while (!sut.finished()) {
    sut.step(0.05);
    touched = touched || sut.forest().contact(sut.truth(0).p_WB, sut.scenario().flight.drone_radius).has_value();
  }
  *x_end = sut.truth(0).p_WB.x();
  return touched;
}

TEST(SimWorld, AvoidsATreeInTheLane) {
  SimWorld sut(one_tree_ahead(1.5));
  ASSERT_EQ(sut.forest().size(), 1u);
  ASSERT_LT(std::abs(sut.forest().trees()[0].y), 0.06);
  double x_end = 0.0;
  EXPECT_FALSE(touches_tree_during_flight(sut, &x_end));
  EXPECT_GT(x_end, 15.0);  // passed the tree
}

TEST(SimWorld, HitsTheTreeWithoutAvoidance) {
  SimWorld sut(one_tree_ahead(0.0));
  double x_end = 0.0;
  EXPECT_TRUE(touches_tree_during_flight(sut, &x_end));
}

TEST(SimWorld, RejectsAndCountsBadInputs) {
  SimWorld sut(small_scenario(2));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(sut.set_drift_estimate(5, Eigen::Vector3d::Zero()), InputResult::kUnknownDrone);
  EXPECT_EQ(sut.set_corrected_position(-1, Eigen::Vector3d::Zero()), InputResult::kUnknownDrone);
  EXPECT_EQ(sut.set_drift_estimate(0, {nan, 0.0, 0.0}), InputResult::kNotFinite);
  EXPECT_EQ(sut.set_yaw_setpoint(1, std::numeric_limits<double>::infinity()), InputResult::kNotFinite);
  EXPECT_EQ(sut.clear_yaw_setpoint(2), InputResult::kUnknownDrone);
  EXPECT_EQ(sut.input_counters().unknown_drone, 3u);
  EXPECT_EQ(sut.input_counters().not_finite, 2u);
  EXPECT_TRUE(sut.planned_trajectory(9, 3.0, 0.1).empty());
  EXPECT_EQ(sut.camera_truth(9).observer.drone, -1);
}

TEST(SimWorld, CorrectedPositionBecomesADriftEstimate) {
  SimWorld sut(small_scenario(2));
  sut.step(1.0);
  const Eigen::Vector3d p_hat = sut.latest_vio(1).p_W - Eigen::Vector3d(0.3, -0.2, 0.1);
  ASSERT_EQ(sut.set_corrected_position(1, p_hat), InputResult::kOk);
  EXPECT_TRUE((sut.estimated_position(1) - p_hat).isZero(1e-12));
}

TEST(SimWorld, FollowsAYawSetpointAndReportsItInTheVioOrientation) {
  SimWorld sut(small_scenario(2));
  sut.set_yaw_setpoint(0, kPi / 2.0);
  sut.step(0.75);
  EXPECT_NEAR(sut.truth(0).yaw, kPi / 4.0, 1e-9);
  const auto& q = sut.latest_vio(0).q_WB;
  EXPECT_NEAR(yaw_from_quaternion(q.w(), q.x(), q.y(), q.z()), kPi / 4.0, 1e-9);
  EXPECT_NEAR(sut.truth(1).yaw, 0.0, 1e-12);
  sut.step(1.0);
  EXPECT_NEAR(sut.truth(0).yaw, kPi / 2.0, 1e-12);
  sut.clear_yaw_setpoint(0);
  sut.step(2.0);
  EXPECT_NEAR(sut.truth(0).yaw, 0.0, 1e-12);
}

TEST(SimWorld, CameraTruthHoldsTheObserverTheOtherDronesAndTheTrees) {
  SimWorld sut(small_scenario(3, 75));
  sut.step(1.0);
  const CameraTruth view = sut.camera_truth(1);
  EXPECT_EQ(view.observer.drone, 1);
  EXPECT_EQ(view.observer.p_WB, sut.truth(1).p_WB);
  ASSERT_EQ(view.others.size(), 2u);
  EXPECT_EQ(view.others[0].drone, 0);
  EXPECT_EQ(view.others[1].drone, 2);
  EXPECT_EQ(view.others[1].p_WB, sut.truth(2).p_WB);
  ASSERT_NE(view.forest, nullptr);
  EXPECT_EQ(view.forest->size(), 75u);
  EXPECT_DOUBLE_EQ(view.t, 1.0);
}

TEST(SimWorld, PlannedTrajectoryStartsAtTheEstimateAndIsTimed) {
  SimWorld sut(small_scenario(2));
  sut.set_drift_estimate(0, {0.0, 0.5, 0.0});
  sut.step(3.0);
  const auto sut_plan = sut.planned_trajectory(0, 3.0, 0.1);
  ASSERT_EQ(sut_plan.size(), 31u);
  EXPECT_DOUBLE_EQ(sut_plan[0].t, 3.0);
  EXPECT_NEAR(sut_plan.back().t, 6.0, 1e-9);
  EXPECT_TRUE((sut_plan[0].p_W - sut.estimated_position(0)).isZero(1e-12));
  for (const auto& s : sut_plan) EXPECT_LE(s.v_W.norm(), sut.scenario().flight.max_speed + 1e-9);
  const auto true_plan = sut.planned_trajectory(0, 3.0, 0.1, PlanFrame::kTrue);
  EXPECT_TRUE((true_plan[0].p_W - sut.truth(0).p_WB).isZero(1e-12));
}

TEST(SimWorld, PlannedTrajectoryPredictsWhereTheDroneFlies) {
  SimWorld sut(small_scenario(2));
  sut.step(2.0);
  const auto plan = sut.planned_trajectory(1, 2.0, 0.5, PlanFrame::kTrue);
  sut.step(2.0);
  // The estimate error drifts by only ~1% of 2 m meanwhile.
  EXPECT_LT((plan.back().p_W - sut.truth(1).p_WB).norm(), 0.05);
}

TEST(SimWorld, FinishesWhenTheDistanceIsCovered) {
  SimWorld sut(load_scenario(YAML::Load("{drones: 2, forest: {trees: 0}, flight: {distance: 5}}"), "<test>"));
  int steps = 0;
  while (!sut.finished() && steps < 1000) {
    sut.step(0.1);
    ++steps;
  }
  EXPECT_TRUE(sut.finished());
  EXPECT_GE(sut.reference().s, 5.0);
  // 0.67 s ramp at 0.75 m/s^2 then 1 m/s: ~5.3 s.
  EXPECT_NEAR(sut.time(), 5.0 + 1.0 / 1.5, 0.15);
}

TEST(SimWorld, FinishesAtTheDurationLimit) {
  SimWorld sut(load_scenario(YAML::Load("{drones: 1, duration_s: 2.0, forest: {trees: 0}}"), "<test>"));
  while (!sut.finished()) sut.step(0.1);
  EXPECT_NEAR(sut.time(), 2.0, 1e-9);
}

}  // namespace
}  // namespace swarmsight::sim

namespace swarmsight::sim {
namespace {

TEST(SimWorldLimits, HugePlanningHorizonIsBounded) {
  SimWorld sut(testing::small_scenario(1));
  EXPECT_EQ(sut.planned_trajectory(0, 1e9, 1.0).size(), 61u);  // capped at 60 s
  EXPECT_EQ(sut.planned_trajectory(0, 10.0, 1e-5).size(), 100001u);
  EXPECT_TRUE(sut.planned_trajectory(0, std::numeric_limits<double>::quiet_NaN(), 0.1).empty());
  EXPECT_TRUE(sut.planned_trajectory(0, 1.0, 0.0).empty());
}

TEST(SimWorldLimits, NonPositiveOrNonFiniteStepDoesNothing) {
  SimWorld sut(testing::small_scenario(1));
  sut.step(0.0);
  sut.step(-1.0);
  sut.step(std::numeric_limits<double>::infinity());
  EXPECT_EQ(sut.ticks(), 0);
  EXPECT_TRUE(sut.vio_samples().empty());
}

}  // namespace
}  // namespace swarmsight::sim

namespace swarmsight::sim {
namespace {

TEST(SimWorldCopy, ACopyFliesOnIndependentlyAndOutlivesTheOriginal) {
  auto original = std::make_unique<SimWorld>(testing::small_scenario(2, 75));
  original->step(1.0);
  SimWorld copy = *original;
  SimWorld moved = std::move(*original);
  original.reset();
  copy.step(5.0);
  moved.step(5.0);
  EXPECT_EQ(copy.truth(0).p_WB, moved.truth(0).p_WB);
  EXPECT_EQ(copy.forest().size(), 75u);
  EXPECT_EQ(copy.camera_truth(0).forest, &copy.forest());
}

}  // namespace
}  // namespace swarmsight::sim

namespace swarmsight::sim {
namespace {

// The geometric detection model both simulators use: what it sees, the noisy
// body-frame measurement, and that it draws noise only for what it sees.
TEST(GeometricDetection, SeesInsideTheFovAndRangeAndDrawsNoiseOnlyThen) {
  const Forest forest({Tree{5.0, 2.0, 0.3, 6.0}});  // a trunk on the line to (10, 4, 2)
  CameraTruth view;
  view.observer.p_WB = {0.0, 0.0, 2.0};
  view.observer.yaw = 0.5 * kPi;  // looking along +y
  view.observer.q_WB = quaternion_from_yaw(view.observer.yaw);
  view.forest = &forest;
  DetectionParams det;
  det.sigma = 0.0;
  Rng noise(7);

  DronePose ahead;
  ahead.p_WB = {0.5, 2.0, 2.3};
  const auto z = geometric_detection(view, ahead, det, noise);
  ASSERT_TRUE(z);
  // Body frame: x forward (= W +y), y left (= W -x), z up.
  EXPECT_NEAR(z->x(), 2.0, 1e-12);
  EXPECT_NEAR(z->y(), -0.5, 1e-12);
  EXPECT_NEAR(z->z(), 0.3, 1e-12);

  DronePose behind, too_far, too_close, occluded, too_high;
  behind.p_WB = {0.0, -2.0, 2.0};
  too_far.p_WB = {0.0, det.range + 0.1, 2.0};
  too_close.p_WB = {0.0, 0.5 * det.min_range, 2.0};
  too_high.p_WB = {0.0, 1.0, 2.0 + 2.0};  // 63° up, beyond the 30° half vertical FoV
  // Occlusion needs a target in range: put the trunk between at 2 m.
  const Forest near_trunk({Tree{0.0, 1.5, 0.3, 6.0}});
  CameraTruth blocked = view;
  blocked.forest = &near_trunk;
  occluded.p_WB = {0.0, 2.5, 2.0};
  det.sigma = 0.2;
  const Rng before = noise;
  EXPECT_FALSE(geometric_detection(view, behind, det, noise));
  EXPECT_FALSE(geometric_detection(view, too_far, det, noise));
  EXPECT_FALSE(geometric_detection(view, too_close, det, noise));
  EXPECT_FALSE(geometric_detection(view, too_high, det, noise));
  EXPECT_FALSE(geometric_detection(blocked, occluded, det, noise));
  Rng untouched = before;
  EXPECT_EQ(untouched.normal(), Rng(noise).normal()) << "a target not seen must not consume noise";
  det.occlusion = false;
  EXPECT_TRUE(geometric_detection(blocked, occluded, det, noise));

  // Seen: exactly three normals, z first, scaled by sigma.
  Rng reference = noise;
  const double nz = reference.normal(), ny = reference.normal(), nx = reference.normal();
  const auto noisy = geometric_detection(view, ahead, det, noise);
  ASSERT_TRUE(noisy);
  EXPECT_NEAR(noisy->x(), 2.0 + 0.2 * nx, 1e-12);
  EXPECT_NEAR(noisy->y(), -0.5 + 0.2 * ny, 1e-12);
  EXPECT_NEAR(noisy->z(), 0.3 + 0.2 * nz, 1e-12);
  EXPECT_EQ(reference.normal(), noise.normal());
}

}  // namespace
}  // namespace swarmsight::sim
