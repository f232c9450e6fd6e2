// The leader's planner and an observer's executor wired back to back (what
// the DDS glue will do over /swarm/observation_tasks and /swarm/task_status),
// with a perfect yaw controller: a task is planned, executed and reported
// DONE; a task the observer rejects frees both drones.
#include <gtest/gtest.h>

#include "swarmsight/execution/observation_executor.hpp"
#include "swarmsight/planning/yaw_planner.hpp"

namespace swarmsight {
namespace {

using execution::DroneState;
using execution::ObservationExecutor;
using planning::DroneInput;
using planning::TaskState;
using planning::YawPlanner;

struct Loop {
  YawPlanner planner{{}, /*leader*/ 1, /*term*/ 2};
  ObservationExecutor executor{{}, /*self*/ 1};
  mapping::KnownMap map;
  DroneState state;  // drone 1, hovering at the origin, heading +y
  std::vector<DroneInput> drones;
  Eigen::MatrixXd P = 0.05 * Eigen::MatrixXd::Identity(6, 6);  // tr_12 = 0.3 m² > 0.2

  Loop() {
    map.set_box({-5, -5, 0}, {5, 5, 3}, false);
    state.p_W = {0, 0, 1.5};
    state.yaw = state.flight_yaw = kPi / 2;
    DroneInput a, b;
    a.id = 1;
    a.p_W = a.p_vio_W = state.p_W;
    a.yaw = state.yaw;
    b.id = 2;
    b.p_W = b.p_vio_W = {2.5, 0.0, 1.5};
    b.yaw = 0.0;  // heading away from 1: ~140° of turn against ~45° for 1, so 1 observes
    drones = {a, b};
  }

  // One 50 ms step of both sides; returns the statuses the executor sent.
  std::vector<planning::TaskStatus> step(double t) {
    for (const auto& task : planner.plan(t, drones, P))
      if (task.observer_id == 1) executor.receive(task);
    const auto out = executor.tick(t, state, map, {});
    for (const auto& s : out.statuses) planner.on_status(t, s);
    state.yaw = out.command.yaw;
    drones[0].yaw = state.yaw;
    return out.statuses;
  }
};

TEST(PlannerExecutorLoop, PlannedTaskIsExecutedAndReportedDone) {
  Loop sut;
  std::vector<TaskState> seen;
  for (int k = 0; k < 100; ++k)
    for (const auto& s : sut.step(0.05 * k)) seen.push_back(s.status);
  ASSERT_GE(seen.size(), 2u);
  EXPECT_EQ(seen[0], TaskState::kAccepted);
  EXPECT_EQ(seen[1], TaskState::kDone);
  EXPECT_EQ(sut.planner.counters().done, 1u);
  EXPECT_TRUE(sut.planner.in_cooldown(1, 2, 5.0));
  EXPECT_EQ(sut.executor.phase(), execution::Phase::kIdle);
}

TEST(PlannerExecutorLoop, RejectedTaskFreesBothDrones) {
  Loop sut;
  sut.map.set_box({1.0, -2.0, 0.0}, {1.2, 2.0, 3.0}, true);  // a wall between 1 and 2
  const auto first = sut.step(0.0);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].status, TaskState::kRejected);
  EXPECT_EQ(first[0].reason, planning::TaskReason::kVisibility);
  EXPECT_TRUE(sut.planner.active_tasks().empty());
  EXPECT_FALSE(sut.planner.is_observing(1));
  EXPECT_FALSE(sut.planner.is_observing(2));
}

}  // namespace
}  // namespace swarmsight
