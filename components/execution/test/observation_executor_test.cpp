#include "swarmsight/execution/observation_executor.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "test_world.hpp"

namespace swarmsight::execution {
namespace {
using namespace testing;

constexpr DroneId kSelf = 3;
double deg(double d) { return d * kPi / 180.0; }

ObservationTask task(std::uint64_t id, double desired_deg, double t_sent = 0.0,
                     std::uint64_t term = 5) {
  ObservationTask t;
  t.task_id = id;
  t.leader_id = 1;
  t.leader_term = term;
  t.observer_id = kSelf;
  t.target_id = 4;
  t.desired_yaw = deg(desired_deg);
  t.turn_time = 2.0 * std::abs(deg(desired_deg)) / (kPi / 3);
  t.hold_time = 1.5;
  // The target 2.5 m away in the direction of the desired yaw.
  t.target_position = Eigen::Vector3d(2.5 * std::cos(t.desired_yaw), 2.5 * std::sin(t.desired_yaw), 1.5);
  t.expires = t_sent + 0.5;
  return t;
}

// A hovering drone in a known free room: every check holds.
struct Room {
  mapping::KnownMap map;
  DroneState state;
  Trajectory traj;
  Room() {
    map.set_box({-5, -5, 0}, {5, 5, 3}, false);
    state.p_W = {0, 0, 1.5};
  }
};

TEST(ObservationExecutor, HugeFiniteYawsNeverGiveANonFiniteCommand) {
  // Found by tests/fuzz/observation_task_fuzz.cpp: yaws of ±1e308 are finite
  // (accepted), but their difference overflowed to inf and the command was NaN.
  Room w;
  ObservationExecutor sut({}, kSelf);
  w.state.yaw = -1e308;
  w.state.flight_yaw = 1e308;
  for (int k = 0; k < 5; ++k) {
    if (k == 1) sut.receive(task(9, 90));
    const auto out = sut.tick(0.1 * k, w.state, w.map, w.traj);
    EXPECT_TRUE(std::isfinite(out.command.yaw)) << "tick " << k;
  }
}

TEST(ObservationExecutor, AcceptsAFeasibleTaskAndStartsTurning) {
  Room w;
  ObservationExecutor sut({}, kSelf);
  ASSERT_EQ(sut.receive(task(9, 90)), ReceiveOutcome::kOk);
  const auto out = sut.tick(0.0, w.state, w.map, w.traj);
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].status, TaskState::kAccepted);
  EXPECT_EQ(out.statuses[0].task_id, 9u);
  EXPECT_EQ(out.statuses[0].leader_term, 5u);
  EXPECT_EQ(out.statuses[0].observer_id, kSelf);
  EXPECT_EQ(sut.phase(), Phase::kTurning);
  EXPECT_EQ(out.command.task_id, 9u);
}

TEST(ObservationExecutor, YawSetPointRampsAtOmega) {
  Room w;
  ObservationExecutor sut({}, kSelf);
  sut.receive(task(9, 90));
  sut.tick(0.0, w.state, w.map, w.traj);
  const auto out = sut.tick(0.3, w.state, w.map, w.traj);  // the drone has not moved yet
  EXPECT_NEAR(out.command.yaw, 0.3 * kPi / 3, 1e-12);
  EXPECT_EQ(sut.phase(), Phase::kTurning);
}

TEST(ObservationExecutor, TurnsHoldsReportsDoneAndReturnsToTheFlightHeading) {
  Room w;
  ObservationExecutor sut({}, kSelf);
  sut.receive(task(9, 90));
  double t_done = -1.0, t_idle = -1.0;
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.05 * k;
    const auto out = sut.tick(t, w.state, w.map, w.traj);
    for (const auto& s : out.statuses)
      if (s.status == TaskState::kDone) t_done = t;
    if (t_done > 0 && t_idle < 0 && sut.phase() == Phase::kIdle) {
      t_idle = t;
      EXPECT_EQ(out.command.task_id, 0u);
      EXPECT_NEAR(out.command.yaw, 0.0, 1e-12);
    }
    w.state.yaw = out.command.yaw;  // a perfect yaw controller
  }
  // 90° at 60°/s = 1.5 s (to within the tolerance and one tick), hold 1.5 s.
  EXPECT_NEAR(t_done, 3.0, 0.15);
  EXPECT_NEAR(t_idle, 4.5, 0.15);
  EXPECT_EQ(sut.counters().done, 1u);
}

TEST(ObservationExecutor, RejectsAnExpiredTaskAsStale) {
  Room w;
  ObservationExecutor sut({}, kSelf);
  sut.receive(task(9, 90, 0.0));
  const auto out = sut.tick(0.6, w.state, w.map, w.traj);
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].status, TaskState::kRejected);
  EXPECT_EQ(out.statuses[0].reason, TaskReason::kStale);
  EXPECT_EQ(out.statuses[0].detail, "expired 0.100 s ago");
}

TEST(ObservationExecutor, RejectsATaskFromAnOlderLeaderTerm) {
  Room w;
  ObservationExecutor sut({}, kSelf);
  sut.receive(task(9, 0, 0.0, 5));
  sut.tick(0.0, w.state, w.map, w.traj);
  sut.receive(task(10, 0, 4.0, 4));
  const auto out = sut.tick(4.0, w.state, w.map, w.traj);
  ASSERT_GE(out.statuses.size(), 1u);  // new tasks first; task 9 may finish in the same tick
  EXPECT_EQ(out.statuses[0].task_id, 10u);
  EXPECT_EQ(out.statuses[0].reason, TaskReason::kStale);
  EXPECT_EQ(out.statuses[0].detail, "leader term 4 is older than 5");
}

TEST(ObservationExecutor, RejectsASecondTaskWhileBusy) {
  Room w;
  ObservationExecutor sut({}, kSelf);
  sut.receive(task(9, 90));
  sut.tick(0.0, w.state, w.map, w.traj);
  sut.receive(task(10, -90, 0.1));
  const auto out = sut.tick(0.1, w.state, w.map, w.traj);
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].task_id, 10u);
  EXPECT_EQ(out.statuses[0].reason, TaskReason::kBusy);
  EXPECT_EQ(out.statuses[0].detail, "executing task 9");
  EXPECT_EQ(sut.current_task()->task_id, 9u);
}

TEST(ObservationExecutor, TaskOfANewerTermSupersedesTheCurrentOne) {
  Room w;
  ObservationExecutor sut({}, kSelf);
  sut.receive(task(9, 90, 0.0, 5));
  sut.tick(0.0, w.state, w.map, w.traj);
  sut.receive(task(20, -45, 0.1, 6));
  const auto out = sut.tick(0.1, w.state, w.map, w.traj);
  ASSERT_EQ(out.statuses.size(), 2u);
  EXPECT_EQ(out.statuses[0].task_id, 9u);
  EXPECT_EQ(out.statuses[0].status, TaskState::kAborted);
  EXPECT_EQ(out.statuses[0].reason, TaskReason::kSuperseded);
  EXPECT_EQ(out.statuses[1].task_id, 20u);
  EXPECT_EQ(out.statuses[1].status, TaskState::kAccepted);
  EXPECT_EQ(sut.current_task()->task_id, 20u);
}

TEST(ObservationExecutor, RejectsForSafetyWhenTheKnownMapEndsAhead) {
  auto map = corridor(3.0);
  ObservationExecutor sut({}, kSelf);
  auto t = task(9, 90);
  t.target_position = {0.0, 2.5, 1.5};
  sut.receive(t);
  const auto out = sut.tick(0.0, flying_state(0.0), map, straight(0.0, 10.0));
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].status, TaskState::kRejected);
  EXPECT_EQ(out.statuses[0].reason, TaskReason::kSafety);
  // t_out = 2.9 s (the sample whose neighbour voxel is beyond x = 3), t_blind = 3 + 1.5 s.
  EXPECT_EQ(out.statuses[0].detail, "a_max*(t_out - t_now - t_turn) = -1.60 m/s < v = 1.00 m/s");
  EXPECT_EQ(sut.phase(), Phase::kIdle);
}

TEST(ObservationExecutor, AcceptsTheSameTurnWithAKnownMapFarAhead) {
  auto map = corridor(12.0);
  ObservationExecutor sut({}, kSelf);
  auto t = task(9, 90);
  t.target_position = {0.0, 2.5, 1.5};
  sut.receive(t);
  const auto out = sut.tick(0.0, flying_state(0.0), map, straight(0.0, 15.0));
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].status, TaskState::kAccepted);
}

TEST(ObservationExecutor, AForwardViewMakesAPartialTurnFitTheKnownMap) {
  // Known free 4.4 m ahead (a 5 m mapping camera less the safety cube); a 60°
  // turn with a 1.5 s hold. Counted blind from the first degree, t_blind =
  // 2 + 1.5 s leaves a_max·(t_out − t_blind) ≈ 0.8 m/s < 1 m/s. With the
  // camera still seeing the path up to 33° off, only 2·27° of the turn and
  // the hold are blind (2.4 s) and the drone can brake inside the map.
  const auto map = corridor(4.4);
  auto t = task(9, 60);
  t.target_position = {1.25, 2.17, 1.5};
  ObservationExecutor paper({}, kSelf);
  paper.receive(t);
  const auto rejected = paper.tick(0.0, flying_state(0.0), map, straight(0.0, 10.0));
  ASSERT_EQ(rejected.statuses.size(), 1u);
  EXPECT_EQ(rejected.statuses[0].status, TaskState::kRejected);
  EXPECT_EQ(rejected.statuses[0].reason, TaskReason::kSafety);

  ExecutorParams p;
  p.forward_view_half_angle = deg(33);
  ObservationExecutor sut(p, kSelf);
  sut.receive(t);
  const auto accepted = sut.tick(0.0, flying_state(0.0), map, straight(0.0, 10.0));
  ASSERT_EQ(accepted.statuses.size(), 1u);
  EXPECT_EQ(accepted.statuses[0].status, TaskState::kAccepted);
}

TEST(ObservationExecutor, AForwardViewStillRejectsALongBlindTurn) {
  // Known free 3 m ahead: a 90° turn is blind for 2·57° / 60°/s + 1.5 s = 3.4 s
  // even with a 33° forward view, longer than the map lasts.
  const auto map = corridor(3.0);
  ExecutorParams p;
  p.forward_view_half_angle = deg(33);
  ObservationExecutor sut(p, kSelf);
  auto t = task(9, 90);
  t.target_position = {0.0, 2.5, 1.5};
  sut.receive(t);
  const auto out = sut.tick(0.0, flying_state(0.0), map, straight(0.0, 10.0));
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].status, TaskState::kRejected);
  EXPECT_EQ(out.statuses[0].reason, TaskReason::kSafety);
}

TEST(ObservationExecutor, RejectsForVisibilityBehindAWall) {
  Room w;
  w.map.set_box({1.0, -2.0, 0.0}, {1.2, 2.0, 3.0}, true);
  ObservationExecutor sut({}, kSelf);
  sut.receive(task(9, 0));
  const auto out = sut.tick(0.0, w.state, w.map, w.traj);
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].reason, TaskReason::kVisibility);
  EXPECT_EQ(out.statuses[0].detail, "an occupied voxel of the known map hides the target");
}

TEST(ObservationExecutor, RejectsForVisibilityOutOfRange) {
  Room w;
  auto t = task(9, 0);
  t.target_position = {4.5, 0.0, 1.5};
  ObservationExecutor sut({}, kSelf);
  sut.receive(t);
  const auto out = sut.tick(0.0, w.state, w.map, w.traj);
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].detail, "target 4.50 m away > max_range 4.00 m");
}

TEST(ObservationExecutor, AbortsTheTurnAndTurnsBackWhenAWallAppears) {
  Room w;
  ObservationExecutor sut({}, kSelf);
  sut.receive(task(9, 90));
  sut.tick(0.0, w.state, w.map, w.traj);
  auto out = sut.tick(0.5, w.state, w.map, w.traj);
  ASSERT_EQ(sut.phase(), Phase::kTurning);
  const double yaw_at_abort = out.command.yaw;
  w.state.yaw = yaw_at_abort;
  w.map.set_box({-2.0, 1.0, 0.0}, {2.0, 1.2, 3.0}, true);  // newly seen between us and the target
  out = sut.tick(0.6, w.state, w.map, w.traj);
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].status, TaskState::kAborted);
  EXPECT_EQ(out.statuses[0].reason, TaskReason::kVisibility);
  EXPECT_EQ(sut.phase(), Phase::kReturning);
  out = sut.tick(0.7, w.state, w.map, w.traj);
  EXPECT_LT(out.command.yaw, yaw_at_abort);  // heading back to the flight heading 0
}

TEST(ObservationExecutor, AbortsTheTurnWhenTheTrajectoryHeadsIntoUnknownSpace) {
  auto map = corridor(12.0);
  ObservationExecutor sut({}, kSelf);
  auto t = task(9, 90);
  t.target_position = {0.0, 2.5, 1.5};
  sut.receive(t);
  ASSERT_EQ(sut.tick(0.0, flying_state(0.0), map, straight(0.0, 15.0)).statuses[0].status,
            TaskState::kAccepted);
  // The flight planner replans: sharp turn toward +y, out of the corridor in ~2 s.
  Trajectory swerve;
  for (double s = 0.2; s <= 10.0; s += 0.1) swerve.push_back({s, {0.2, s - 0.2, 1.5}, {0, 1, 0}});
  const auto out = sut.tick(0.2, flying_state(0.2), map, swerve);
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].status, TaskState::kAborted);
  EXPECT_EQ(out.statuses[0].reason, TaskReason::kSafety);
}

TEST(ObservationExecutor, RechecksTheTargetAtItsFormationOffsetWhileFlying) {
  // Target 2.5 m to the left at acceptance; both fly +x in formation. At
  // x = 4 the stale absolute position would be 4.7 m away (> 4 m).
  auto map = corridor(20.0);
  ObservationExecutor sut({}, kSelf);
  auto t = task(9, 90);
  t.target_position = {0.0, 2.5, 1.5};
  sut.receive(t);
  sut.tick(0.0, flying_state(0.0), map, straight(0.0, 20.0));
  const auto out = sut.tick(4.0, flying_state(4.0), map, straight(4.0, 15.0));
  EXPECT_TRUE(out.statuses.empty());
  EXPECT_EQ(sut.phase(), Phase::kTurning);
}

TEST(ObservationExecutor, IgnoresTasksForOtherDronesAndDuplicates) {
  ObservationExecutor sut({}, kSelf);
  auto other = task(9, 90);
  other.observer_id = 8;
  EXPECT_EQ(sut.receive(other), ReceiveOutcome::kNotForMe);
  EXPECT_EQ(sut.receive(task(10, 90)), ReceiveOutcome::kOk);
  EXPECT_EQ(sut.receive(task(10, 90)), ReceiveOutcome::kDuplicate);
  EXPECT_EQ(sut.counters().duplicates, 1u);
}

TEST(ObservationExecutor, NaNStateKeepsTheLastCommandAndIsCounted) {
  Room w;
  ObservationExecutor sut({}, kSelf);
  sut.receive(task(9, 90));
  sut.tick(0.0, w.state, w.map, w.traj);
  const auto before = sut.tick(0.3, w.state, w.map, w.traj);
  auto bad = w.state;
  bad.yaw = std::numeric_limits<double>::quiet_NaN();
  const auto out = sut.tick(0.4, bad, w.map, w.traj);
  EXPECT_EQ(out.command.yaw, before.command.yaw);
  EXPECT_EQ(sut.counters().invalid_states, 1u);
}

TEST(ObservationExecutor, RejectsATaskWithNaNFields) {
  Room w;
  auto t = task(9, 90);
  t.desired_yaw = std::numeric_limits<double>::quiet_NaN();
  ObservationExecutor sut({}, kSelf);
  sut.receive(t);
  const auto out = sut.tick(0.0, w.state, w.map, w.traj);
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].status, TaskState::kRejected);
  EXPECT_EQ(out.statuses[0].reason, TaskReason::kNone);
  EXPECT_EQ(sut.counters().invalid_tasks, 1u);
}

TEST(ObservationExecutor, AbortsWhenTheYawIsNeverReached) {
  Room w;
  ObservationExecutor sut({}, kSelf);
  sut.receive(task(9, 90));
  TaskReason reason = TaskReason::kStale;
  for (int k = 0; k <= 100 && reason == TaskReason::kStale; ++k)  // the drone does not turn
    for (const auto& s : sut.tick(0.05 * k, w.state, w.map, w.traj).statuses)
      if (s.status == TaskState::kAborted) reason = s.reason;
  EXPECT_EQ(reason, TaskReason::kNone);
  EXPECT_EQ(sut.phase(), Phase::kReturning);
}

TEST(ExecutorParams, RejectsANonPositiveDeceleration) {
  ExecutorParams p;
  p.a_max = 0.0;
  try {
    params::validate(p, "observation_executor");
    FAIL() << "no error";
  } catch (const params::ParamError& e) {
    EXPECT_STREQ(e.what(), "observation_executor: parameter 'a_max' = 0 violates rule: > 0");
  }
}

}  // namespace
}  // namespace swarmsight::execution

namespace swarmsight::execution {
namespace {

TEST(ExecutorParams, LoadFromYamlIncludingTheCameraOffset) {
  const auto p = params::load<ExecutorParams>(
      YAML::Load("a_max: 2.5\ncamera_offset_B: [0.12, 0.0, 0.03]\nhold_counts_as_blind: false"),
      "observation_executor");
  EXPECT_DOUBLE_EQ(p.a_max, 2.5);
  EXPECT_DOUBLE_EQ(p.camera_offset_B[0], 0.12);
  EXPECT_FALSE(p.hold_counts_as_blind);
}

TEST(KnownMapParams, LoadFromYamlRejectsAStrideOfZero) {
  try {
    params::load<mapping::KnownMapParams>(YAML::Load("pixel_stride: 0"), "local_mapper");
    FAIL() << "no error";
  } catch (const params::ParamError& e) {
    EXPECT_STREQ(e.what(), "local_mapper: parameter 'pixel_stride' = 0 violates rule: in [1, 64]");
  }
}

}  // namespace
}  // namespace swarmsight::execution
