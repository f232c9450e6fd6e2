// The planner loop over real DDS between real containers (issue 4):
//   leader container (drone 1): fake_drift_filter (a SharedDriftFilter with
//     drones 1 and 2 and a large drift variance) + yaw_planner
//   observer container (drone 2): local_mapper + observation_executor
// The test plays the drone: it publishes drone 2's VIO odometry with the yaw
// following the yaw commands, the obstacle point cloud its sensor sees and a
// hovering planned path, and watches the tasks, statuses and yaw commands.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>

#include <Eigen/Core>

#include "container_test.hpp"
#include "drone_player.hpp"
#include "swarmsight/common/angles.hpp"

namespace swarmsight {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;
using runtime::ProcessGroup;
using runtime::QosPreset;
using Status = swarmsight_msgs::msg::TaskStatus;
using testing::wall_now;
namespace StatusC = swarmsight_msgs::msg::TaskStatus_Constants;

const Eigen::Vector3d kObserverPos(2.0, 0.0, 1.0);  // drone 2, VIO = corrected (zero drift)

class PlannerComponents : public testing::ContainerTest {
 protected:
  PlannerComponents() : ContainerTest(PLANNER_FAKE_COMPONENT_DIR) {}

  // Leader: drone 1 at the origin facing away (yaw pi), drone 2 at (2, 0, 1)
  // with yaw pi/2: drone 2 has the smaller turn toward the other, so it observes.
  // pair_cooldown: after DONE the pair waits this long for its next task.
  void start_leader(double pair_cooldown = 1.0) {
    start_drone(1, write_config("leader.yaml",
                                "container: {leader: 'on', status_period_s: 0}\n"
                                "components:\n"
                                "  - component: fake_drift_filter\n"
                                "    params: {id_a: 1, id_b: 2, p_a: [0, 0, 1], p_b: [2, 0, 1], yaw_a: 3.14159,\n"
                                "             yaw_b: 1.5708, variance: 0.1}\n"
                                "  - component: yaw_planner\n"
                                "    params: {hold_time: 0.5, pair_cooldown: " + std::to_string(pair_cooldown) +
                                    ", rejected_cooldown: 0.5,\n"
                                "             task_lifespan: 1.0, status_timeout: 1.0}\n"));
  }
  void start_observer(bool with_mapper = true) {
    std::string cfg = "container: {leader: 'off', status_period_s: 0}\ncomponents:\n";
    if (with_mapper) cfg += "  - component: local_mapper\n";
    cfg += "  - component: observation_executor\n    params: {tick_hz: 50}\n";
    start_drone(2, write_config("observer.yaml", cfg));
  }

  // Plays drone 2 until `done()` or the deadline (testing::DronePlayer: the
  // yaw follows the yaw commands); the cloud and the path go out at once.
  bool play(const std::function<bool()>& done, std::chrono::milliseconds deadline) {
    drone2_->restart_rates();
    return drone2_->play(done, deadline);
  }

  void make_ports() {
    tasks_ = std::make_unique<testing::Probe<swarmsight_msgs::msg::ObservationTask>>(
        tp_, runtime::topics::kObservationTasks, QosPreset::kCommand);
    statuses_ = std::make_unique<testing::Probe<Status>>(tp_, runtime::topics::kTaskStatus, QosPreset::kEvent);
    commands_ = std::make_unique<testing::Probe<swarmsight_msgs::msg::YawCommand>>(tp_, "/drone_2/yaw_command",
                                                                                   QosPreset::kCommand);
    drone2_ = std::make_unique<testing::DronePlayer>(tp_, 2, kObserverPos, kPi / 2, *commands_);
  }

  testing::TestParticipant tp_;
  std::unique_ptr<testing::Probe<swarmsight_msgs::msg::ObservationTask>> tasks_;
  std::unique_ptr<testing::Probe<Status>> statuses_;
  std::unique_ptr<testing::Probe<swarmsight_msgs::msg::YawCommand>> commands_;
  std::unique_ptr<testing::DronePlayer> drone2_;
};

const Status* find_status(const std::vector<Status>& v, uint64_t task, uint8_t state) {
  for (const auto& s : v)
    if (s.task_id() == task && s.status() == state) return &s;
  return nullptr;
}

TEST_F(PlannerComponents, LeaderPlansObserverTurnsHoldsAndReportsDone) {
  make_ports();
  drone2_->cloud = testing::fibonacci_sphere(kObserverPos, 5.0, 3000);  // free space all around, obstacles 5 m away
  start_observer();
  // The default 4 s cooldown: the return (~1.4 s) ends before the next task
  // (one could be accepted while returning).
  start_leader(/*pair_cooldown=*/4.0);

  // The first task the observer accepts and completes (an earlier one may be
  // lost to discovery; the planner's status time-out frees the pair again).
  uint64_t done_task = 0;
  ASSERT_TRUE(play(
      [&] {
        for (const auto& s : statuses_->samples())
          if (s.status() == StatusC::DONE) {
            done_task = s.task_id();
            return true;
          }
        return false;
      },
      20s))
      << "no DONE\nleader:\n" << log_of(1) << "\nobserver:\n" << log_of(2);

  const auto tasks = tasks_->samples();
  const swarmsight_msgs::msg::ObservationTask* task = nullptr;
  for (const auto& t : tasks)
    if (t.task_id() == done_task) task = &t;
  ASSERT_NE(task, nullptr);
  EXPECT_EQ(task->observer_id(), 2u) << "drone 2 has the smaller turn";
  EXPECT_EQ(task->target_id(), 1u);
  EXPECT_EQ(task->leader_id(), 1u);
  EXPECT_EQ(task->leader_term(), 1u) << "leader: on activates with term 1";
  EXPECT_NEAR(task->target_position().x(), 0.0, 1e-9) << "target in the observer's VIO frame";
  // Drone 2 looks toward -x: the desired yaw is near pi (the ellipse's edge, not its centre).
  EXPECT_GT(std::abs(angle_diff(task->desired_yaw(), kPi / 2)), 1.0);
  EXPECT_LT(std::abs(angle_diff(task->desired_yaw(), kPi)), 0.5);

  const auto statuses = statuses_->samples();
  const Status* accepted = find_status(statuses, done_task, StatusC::ACCEPTED);
  ASSERT_NE(accepted, nullptr) << "DONE without ACCEPTED";
  EXPECT_LT(runtime::from_msg_time(accepted->header().stamp()),
            runtime::from_msg_time(find_status(statuses, done_task, StatusC::DONE)->header().stamp()));
  EXPECT_EQ(accepted->leader_id(), 1u);
  EXPECT_EQ(accepted->leader_term(), 1u);

  // The commands of this task ramp from pi/2 toward the desired yaw at about
  // omega (pi/3 rad/s at 50 Hz: <= ~0.021 rad per command), through
  // intermediate yaws, and reach it.
  std::vector<double> yaws, stamps;
  for (const auto& c : commands_->samples())
    if (c.task_id() == done_task) {
      yaws.push_back(c.yaw());
      stamps.push_back(runtime::from_msg_time(c.header().stamp()));
    }
  ASSERT_GE(yaws.size(), 10u);
  int intermediate = 0;
  for (size_t i = 1; i < yaws.size(); ++i) {
    // A rate bound, not a per-command one: on a loaded host an executor tick
    // can come late, and then one command legitimately covers more angle.
    const double dt = std::max(0.0, stamps[i] - stamps[i - 1]);
    EXPECT_LE(std::abs(angle_diff(yaws[i], yaws[i - 1])), kPi / 3.0 * dt * 1.2 + 0.03)
        << "the set-point turns faster than omega at command " << i << " (dt " << dt << " s)";
    const double from_start = std::abs(angle_diff(yaws[i], kPi / 2));
    if (from_start > 0.2 && std::abs(angle_diff(yaws[i], task->desired_yaw())) > 0.2) ++intermediate;
  }
  EXPECT_GE(intermediate, 10) << "the yaw must turn, not jump";
  double closest = 10.0;
  for (double y : yaws) closest = std::min(closest, std::abs(angle_diff(y, task->desired_yaw())));
  EXPECT_LT(closest, 0.06);

  // After DONE the set-point returns to the flight heading (pi/2, the yaw
  // before the task: the drone hovers) and the command goes back to task 0.
  ASSERT_TRUE(play(
      [&] {
        const auto c = commands_->samples();
        bool after = false;
        for (const auto& x : c) {
          if (x.task_id() == done_task) after = true;
          if (after && x.task_id() == 0 && std::abs(angle_diff(x.yaw(), kPi / 2)) < 0.06) return true;
        }
        return false;
      },
      10s))
      << "no return to the flight heading";
}

TEST_F(PlannerComponents, WallHidingTheTargetIsRejectedAndThePlannerFreesBothDrones) {
  make_ports();
  drone2_->cloud = testing::fibonacci_sphere(kObserverPos, 5.0, 3000);
  // A wall at x = 1 m between the observer (x = 2) and the target (x = 0).
  for (double y = -1.5; y <= 1.5; y += 0.05)
    for (double z = 0.0; z <= 2.0; z += 0.05) drone2_->cloud.emplace_back(1.0, y, z);
  start_observer();
  start_leader();

  uint64_t rejected = 0;
  ASSERT_TRUE(play(
      [&] {
        for (const auto& s : statuses_->samples())
          if (s.status() == StatusC::REJECTED && s.reason() == StatusC::REASON_VISIBILITY) {
            rejected = s.task_id();
            return true;
          }
        return false;
      },
      20s))
      << "no VISIBILITY rejection\nleader:\n" << log_of(1) << "\nobserver:\n" << log_of(2);
  for (const auto& s : statuses_->samples()) {
    EXPECT_NE(s.status(), StatusC::ACCEPTED) << "task " << s.task_id() << " accepted behind a wall";
    EXPECT_NE(s.status(), StatusC::DONE);
  }
  // Freed: after the rejected cooldown (0.5 s) the planner sends the pair a
  // new task (it would not while the rejected one still held the drones).
  const double t_rejected = wall_now();
  ASSERT_TRUE(play(
      [&] {
        for (const auto& t : tasks_->samples())
          if (t.task_id() > rejected) return true;
        return false;
      },
      10s))
      << "the planner did not free the drones after REJECTED";
  EXPECT_GE(wall_now() - t_rejected, 0.3) << "the next task must wait for the cooldown";
  for (const auto& c : commands_->samples())
    EXPECT_NEAR(angle_diff(c.yaw(), kPi / 2), 0.0, 1e-6) << "a rejected task must not turn the drone";
}

TEST_F(PlannerComponents, WithoutAMapperTasksAreRejectedForSafetyAndWithoutAFilterThePlannerSaysSo) {
  make_ports();
  start_observer(/*with_mapper=*/false);
  start_leader();
  // A leader container without any drift filter: drone 3.
  start_drone(3, write_config("nofilter.yaml",
                              "container: {leader: 'on', status_period_s: 0}\n"
                              "components:\n  - component: yaw_planner\n"));
  std::string detail;
  ASSERT_TRUE(play(
      [&] {
        for (const auto& s : statuses_->samples())
          if (s.status() == StatusC::REJECTED && s.reason() == StatusC::REASON_SAFETY) {
            detail = s.detail();
            return true;
          }
        return false;
      },
      20s))
      << log_of(2);
  EXPECT_EQ(detail, "no known map");
  ASSERT_TRUE(testing::wait_until([&] { return log_of(3).find("no drift filter on the blackboard") != std::string::npos; },
                                  10s))
      << log_of(3);
}

}  // namespace
}  // namespace swarmsight
