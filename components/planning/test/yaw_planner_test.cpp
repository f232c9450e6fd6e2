#include "swarmsight/planning/yaw_planner.hpp"

#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "swarmsight/common/angles.hpp"
#include "swarmsight/common/chi2.hpp"
#include "swarmsight/planning/yaw_geometry.hpp"

namespace swarmsight::planning {
namespace {

double deg(double d) { return d * kPi / 180.0; }

DroneInput drone(DroneId id, double x, double y, double yaw_deg = 0.0) {
  DroneInput d;
  d.id = id;
  d.p_W = {x, y, 1.0};
  d.p_vio_W = d.p_W;
  d.yaw = deg(yaw_deg);
  return d;
}

// Independent drifts: P = blockdiag(var_i · I3), so tr_ij = 3 (var_i + var_j).
Eigen::MatrixXd independent(const std::vector<double>& var) {
  const int n = static_cast<int>(var.size());
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (int i = 0; i < n; ++i) P.block<3, 3>(3 * i, 3 * i) = var[i] * Eigen::Matrix3d::Identity();
  return P;
}

constexpr double kHigh = 0.05;  // tr = 0.3 for two such drones: above 0.2
constexpr double kLow = 0.02;   // tr = 0.12: below

TaskStatus status_of(const ObservationTask& t, TaskState s, TaskReason r = TaskReason::kNone) {
  TaskStatus st;
  st.task_id = t.task_id;
  st.leader_term = t.leader_term;
  st.observer_id = t.observer_id;
  st.target_id = t.target_id;
  st.status = s;
  st.reason = r;
  return st;
}

TEST(YawPlanner, CreatesATaskForAPairAboveTheThreshold) {
  YawPlanner sut({}, 7, 3);
  const auto tasks = sut.plan(10.0, {drone(1, 0, 0), drone(2, 2, 0)}, independent({kHigh, kHigh}));
  ASSERT_EQ(tasks.size(), 1u);
  EXPECT_EQ(tasks[0].leader_id, 7u);
  EXPECT_EQ(tasks[0].leader_term, 3u);
  EXPECT_EQ(tasks[0].task_id, 1u);
  EXPECT_DOUBLE_EQ(tasks[0].expires, 10.0 + sut.params().task_lifespan);
  EXPECT_DOUBLE_EQ(tasks[0].hold_time, 1.5);
}

TEST(YawPlanner, IgnoresAPairBelowTheThreshold) {
  YawPlanner sut({}, 7, 3);
  EXPECT_TRUE(sut.plan(0.0, {drone(1, 0, 0), drone(2, 2, 0)}, independent({kLow, kLow})).empty());
}

TEST(YawPlanner, IgnoresAPairOutOfRange) {
  YawPlanner sut({}, 7, 3);
  EXPECT_TRUE(sut.plan(0.0, {drone(1, 0, 0), drone(2, 4.5, 0)}, independent({kHigh, kHigh})).empty());
}

TEST(YawPlanner, TakesAPairJustOutOfRangeWhenItsDistanceIsUncertain) {
  // 3.4 m apart along x; σ_x of the relative position = sqrt(2·0.06) ≈ 0.35 m,
  // so distance − 2σ ≈ 2.7 m <= 3 m: worth a try.
  YawPlanner sut({}, 7, 3);
  const auto tasks = sut.plan(0.0, {drone(1, 0, 0), drone(2, 3.4, 0)}, independent({0.06, 0.06}));
  EXPECT_EQ(tasks.size(), 1u);
}

TEST(YawPlanner, UncertaintyAcrossTheLineOfSightDoesNotExtendTheRange) {
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(6, 6);
  const Eigen::Vector3d var(1e-4, 0.15, 0.01);  // all in y and z, none along x
  P.block<3, 3>(0, 0) = var.asDiagonal();
  P.block<3, 3>(3, 3) = var.asDiagonal();
  YawPlanner sut({}, 7, 3);
  EXPECT_TRUE(sut.plan(0.0, {drone(1, 0, 0), drone(2, 3.4, 0)}, P).empty());
}

TEST(YawPlanner, ObserverIsTheDroneWithTheSmallerTurn) {
  // 1 at the origin heading +x toward 2: no turn; 2 heads +x, away from 1.
  YawPlanner sut({}, 7, 3);
  const auto tasks =
      sut.plan(0.0, {drone(1, 0, 0, 0.0), drone(2, 2.5, 0, 0.0)}, independent({kHigh, kHigh}));
  ASSERT_EQ(tasks.size(), 1u);
  EXPECT_EQ(tasks[0].observer_id, 1u);
  EXPECT_EQ(tasks[0].target_id, 2u);
  EXPECT_NEAR(tasks[0].desired_yaw, 0.0, 1e-12);
  EXPECT_NEAR(tasks[0].turn_time, 0.0, 1e-12);
}

TEST(YawPlanner, ObserverSelectionComparesWrappedAngles) {
  // 1 needs bearing 180° and heads -179° (1° away once wrapped, 359° if not);
  // 2 needs 0° and heads 60°.
  YawPlanner sut({}, 7, 3);
  const auto tasks =
      sut.plan(0.0, {drone(1, 0, 0, -179.0), drone(2, -2.5, 0, 60.0)}, independent({kHigh, kHigh}));
  ASSERT_EQ(tasks.size(), 1u);
  EXPECT_EQ(tasks[0].observer_id, 1u);
}

TEST(YawPlanner, TurnTimeIsTwiceTheTurnOverOmega) {
  YawPlanner sut({}, 7, 3);
  // Both face away from each other: one must turn (paper eq. t_turn).
  const auto tasks =
      sut.plan(0.0, {drone(1, 0, 0, 180.0), drone(2, 0, 2.5, 90.0)}, independent({kHigh, kHigh}));
  ASSERT_EQ(tasks.size(), 1u);
  const auto& t = tasks[0];
  const double yaw_obs = t.observer_id == 1 ? deg(180.0) : deg(90.0);
  EXPECT_NEAR(t.turn_time, 2.0 * std::abs(angle_diff(t.desired_yaw, yaw_obs)) / (kPi / 3), 1e-12);
  EXPECT_GT(t.turn_time, 0.5);
}

TEST(YawPlanner, TargetPositionIsInTheObserversVioFrame) {
  auto a = drone(1, 0, 0);
  auto b = drone(2, 2.5, 0, 180.0);
  a.p_vio_W = {10.0, -5.0, 1.2};  // a's VIO has drifted by (10, -5, 0.2)
  YawPlanner sut({}, 7, 3);
  const auto tasks = sut.plan(0.0, {a, b}, independent({kHigh, kHigh}));
  ASSERT_EQ(tasks.size(), 1u);
  ASSERT_EQ(tasks[0].observer_id, 1u);
  EXPECT_TRUE(tasks[0].target_position.isApprox(Eigen::Vector3d(12.5, -5.0, 1.2)));
}

TEST(YawPlanner, WorstPairIsServedFirst) {
  // Two separate pairs 20 m apart; the second pair is more uncertain.
  YawPlanner sut({}, 7, 3);
  const auto tasks = sut.plan(0.0, {drone(1, 0, 0), drone(2, 2, 0), drone(3, 20, 0), drone(4, 22, 0)},
                              independent({kHigh, kHigh, 0.2, 0.2}));
  ASSERT_EQ(tasks.size(), 2u);
  EXPECT_EQ(tasks[0].observer_id, 3u);
  EXPECT_EQ(tasks[1].observer_id, 1u);
}

TEST(YawPlanner, ADroneObservesOneTargetButMayBeAnothersTarget) {
  // 1 heads +x and sees both 2 and 3 without turning; it takes the first,
  // and 3 observes 1 instead.
  // 2 and 3 drift together (fully correlated), so only the pairs with 1 are
  // uncertain; equal tr, the tie goes to the smaller ids (1, 2).
  Eigen::MatrixXd P = independent({kHigh, 0.2, 0.2});
  P.block<3, 3>(3, 6) = P.block<3, 3>(6, 3) = 0.2 * Eigen::Matrix3d::Identity();
  YawPlanner sut({}, 7, 3);
  const auto tasks =
      sut.plan(0.0, {drone(1, 0, 0, 0.0), drone(2, 2, 0.2, 0.0), drone(3, 2, -0.2, 0.0)}, P);
  ASSERT_EQ(tasks.size(), 2u);
  EXPECT_EQ(tasks[0].observer_id, 1u);
  EXPECT_EQ(tasks[0].target_id, 2u);
  EXPECT_EQ(tasks[1].observer_id, 3u);
  EXPECT_EQ(tasks[1].target_id, 1u);
}

TEST(YawPlanner, BusyObserverIsNotGivenAnotherTask) {
  YawPlanner sut({}, 7, 3);
  const std::vector<DroneInput> d = {drone(1, 0, 0, 0.0), drone(2, 2, 0, 0.0)};
  const auto first = sut.plan(0.0, d, independent({kHigh, kHigh}));
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(sut.on_status(0.1, status_of(first[0], TaskState::kAccepted)), StatusOutcome::kOk);
  EXPECT_TRUE(sut.is_observing(1));
  EXPECT_TRUE(sut.plan(0.2, d, independent({kHigh, kHigh})).empty());
}

TEST(YawPlanner, PairInCooldownAfterDoneIsNotRetasked) {
  YawPlanner sut({}, 7, 3);
  const std::vector<DroneInput> d = {drone(1, 0, 0), drone(2, 2, 0)};
  const auto P = independent({kHigh, kHigh});
  const auto first = sut.plan(0.0, d, P);
  ASSERT_EQ(first.size(), 1u);
  sut.on_status(0.1, status_of(first[0], TaskState::kAccepted));
  sut.on_status(2.0, status_of(first[0], TaskState::kDone));
  EXPECT_FALSE(sut.is_observing(1));
  EXPECT_TRUE(sut.in_cooldown(2, 1, 5.9));
  EXPECT_TRUE(sut.plan(5.9, d, P).empty());
  EXPECT_EQ(sut.plan(6.1, d, P).size(), 1u);
}

TEST(YawPlanner, RejectionFreesBothDronesWithTheShorterCooldown) {
  YawPlanner sut({}, 7, 3);
  const std::vector<DroneInput> d = {drone(1, 0, 0), drone(2, 2, 0)};
  const auto P = independent({kHigh, kHigh});
  const auto first = sut.plan(0.0, d, P);
  ASSERT_EQ(first.size(), 1u);
  sut.on_status(0.1, status_of(first[0], TaskState::kRejected, TaskReason::kSafety));
  EXPECT_FALSE(sut.is_observing(1));
  EXPECT_TRUE(sut.active_tasks().empty());
  EXPECT_EQ(sut.counters().rejected[static_cast<int>(TaskReason::kSafety)], 1u);
  EXPECT_TRUE(sut.plan(2.0, d, P).empty());
  EXPECT_EQ(sut.plan(2.2, d, P).size(), 1u);
}

TEST(YawPlanner, FreesDronesWhenNoStatusArrives) {
  YawPlanner sut({}, 7, 3);
  const std::vector<DroneInput> d = {drone(1, 0, 0), drone(2, 2, 0)};
  const auto P = independent({kHigh, kHigh});
  ASSERT_EQ(sut.plan(0.0, d, P).size(), 1u);
  sut.plan(0.9, d, P);
  EXPECT_TRUE(sut.is_observing(1));
  sut.plan(1.1, d, P);  // status_timeout = 1 s
  EXPECT_FALSE(sut.is_observing(1));
  EXPECT_EQ(sut.counters().timeouts_no_ack, 1u);
  EXPECT_TRUE(sut.in_cooldown(1, 2, 1.2));
}

TEST(YawPlanner, AcceptedTaskTimesOutAfterTurnHoldAndSlack) {
  YawPlanner sut({}, 7, 3);
  const std::vector<DroneInput> d = {drone(1, 0, 0), drone(2, 2, 0)};
  const auto P = independent({kHigh, kHigh});
  const auto t = sut.plan(0.0, d, P);
  ASSERT_EQ(t.size(), 1u);
  sut.on_status(0.5, status_of(t[0], TaskState::kAccepted));
  const double deadline = 0.5 + t[0].turn_time + t[0].hold_time + 1.0;
  sut.plan(deadline - 0.01, d, P);
  EXPECT_TRUE(sut.is_observing(1));
  sut.plan(deadline + 0.01, d, P);
  EXPECT_FALSE(sut.is_observing(1));
  EXPECT_EQ(sut.counters().timeouts_no_result, 1u);
}

TEST(YawPlanner, IgnoresStatusFromAnotherTermOrTaskOrObserver) {
  YawPlanner sut({}, 7, 3);
  const auto t = sut.plan(0.0, {drone(1, 0, 0), drone(2, 2, 0)}, independent({kHigh, kHigh}));
  ASSERT_EQ(t.size(), 1u);
  auto old_term = status_of(t[0], TaskState::kDone);
  old_term.leader_term = 2;
  auto unknown = status_of(t[0], TaskState::kDone);
  unknown.task_id = 99;
  auto wrong = status_of(t[0], TaskState::kDone);
  wrong.observer_id = 2;
  EXPECT_EQ(sut.on_status(0.1, old_term), StatusOutcome::kStaleTerm);
  EXPECT_EQ(sut.on_status(0.1, unknown), StatusOutcome::kUnknownTask);
  EXPECT_EQ(sut.on_status(0.1, wrong), StatusOutcome::kWrongObserver);
  EXPECT_STREQ(to_string(StatusOutcome::kWrongObserver), "observer does not match the task");
  EXPECT_TRUE(sut.is_observing(1));
  EXPECT_EQ(sut.on_status(0.1, status_of(t[0], TaskState::kAccepted)), StatusOutcome::kOk);
  EXPECT_EQ(sut.on_status(0.2, status_of(t[0], TaskState::kAccepted)), StatusOutcome::kDuplicate);
}

TEST(YawPlanner, NewLeaderTermForgetsTheOldTasks) {
  YawPlanner sut({}, 7, 3);
  ASSERT_EQ(sut.plan(0.0, {drone(1, 0, 0), drone(2, 2, 0)}, independent({kHigh, kHigh})).size(), 1u);
  sut.set_leader(7, 4);
  EXPECT_TRUE(sut.active_tasks().empty());
  EXPECT_FALSE(sut.is_observing(1));
}

TEST(YawPlanner, CovarianceOfTheWrongSizeIsCountedAndPlansNothing) {
  YawPlanner sut({}, 7, 3);
  EXPECT_TRUE(sut.plan(0.0, {drone(1, 0, 0), drone(2, 2, 0)}, independent({kHigh})).empty());
  EXPECT_EQ(sut.counters().bad_covariance, 1u);
}

TEST(YawPlanner, DroneWithNaNPositionIsSkippedAndCounted) {
  auto bad = drone(2, 2, 0);
  bad.p_W.x() = std::nan("");
  YawPlanner sut({}, 7, 3);
  EXPECT_TRUE(sut.plan(0.0, {drone(1, 0, 0), bad}, independent({kHigh, kHigh})).empty());
  EXPECT_EQ(sut.counters().invalid_drones, 1u);
}

TEST(YawPlanner, DuplicateDroneIdIsSkippedAndCounted) {
  YawPlanner sut({}, 7, 3);
  sut.plan(0.0, {drone(1, 0, 0), drone(1, 2, 0)}, independent({kHigh, kHigh}));
  EXPECT_EQ(sut.counters().duplicate_drones, 1u);
  EXPECT_TRUE(sut.active_tasks().empty());
}

TEST(YawPlanner, CallbackCovarianceGivesTheSameTasksAsTheMatrix) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.0, 12.0), V(0.01, 0.2), Y(-kPi, kPi);
  std::vector<DroneInput> d;
  std::vector<double> var;
  for (DroneId i = 0; i < 40; ++i) {
    d.push_back(drone(i, U(rng), U(rng), Y(rng) * 180 / kPi));
    var.push_back(V(rng));
  }
  const auto P = independent(var);
  YawPlanner a({}, 7, 3), b({}, 7, 3);
  const auto ta = a.plan(0.0, d, P);
  const auto tb = b.plan(0.0, d, [&](std::size_t i, std::size_t j) -> Eigen::Matrix3d {
    return P.block<3, 3>(3 * i, 3 * i) + P.block<3, 3>(3 * j, 3 * j);
  });
  ASSERT_EQ(ta.size(), tb.size());
  ASSERT_GT(ta.size(), 5u);
  for (std::size_t k = 0; k < ta.size(); ++k) {
    EXPECT_EQ(ta[k].observer_id, tb[k].observer_id);
    EXPECT_EQ(ta[k].target_id, tb[k].target_id);
    EXPECT_DOUBLE_EQ(ta[k].desired_yaw, tb[k].desired_yaw);
  }
}

TEST(YawPlanner, GridFindsExactlyThePairsThatBruteForceFinds) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-15.0, 15.0), Z(0.0, 3.0), V(0.01, 0.3);
  std::vector<DroneInput> d;
  std::vector<double> var;
  for (DroneId i = 0; i < 300; ++i) {
    auto x = drone(i, U(rng), U(rng));
    x.p_W.z() = Z(rng);
    d.push_back(x);
    var.push_back(V(rng));
  }
  const PlannerParams p;
  std::size_t expected = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    for (std::size_t j = i + 1; j < d.size(); ++j) {
      const double tr = 3.0 * (var[i] + var[j]);
      const double dist = (d[i].p_W - d[j].p_W).norm();
      const double margin = std::min(p.range_sigma * std::sqrt(var[i] + var[j]), p.range_margin_max);
      expected += tr >= p.threshold && dist - margin <= p.sensing_range;
    }
  YawPlanner sut(p, 7, 3);
  sut.plan(0.0, d, independent(var));
  EXPECT_EQ(sut.last_cycle().candidates, expected);
  EXPECT_GT(expected, 50u);
}

TEST(YawPlanner, SpreadOutSwarmDoesNotVisitAllPairs) {
  std::vector<DroneInput> d;
  for (DroneId i = 0; i < 1000; ++i) d.push_back(drone(i, 3.0 * (i % 40), 3.0 * (i / 40)));
  YawPlanner sut({}, 7, 3);
  // The callback flavour: no 3000 × 3000 matrix needed for this test.
  sut.plan(0.0, d, [](std::size_t, std::size_t) -> Eigen::Matrix3d {
    return 2 * kHigh * Eigen::Matrix3d::Identity();
  });
  EXPECT_LT(sut.last_cycle().pairs_examined, 20u * 1000u);  // n² / 2 would be 499 500
  EXPECT_GT(sut.last_cycle().tasks, 400u);
}

TEST(PlannerParams, RejectsAFovOfAFullTurn) {
  PlannerParams p;
  p.horizontal_fov = 7.0;
  try {
    params::validate(p, "yaw_planner");
    FAIL() << "no error";
  } catch (const params::ParamError& e) {
    EXPECT_STREQ(e.what(), "yaw_planner: parameter 'horizontal_fov' = 7 violates rule: in (0, 6.28319)");
  }
}

}  // namespace
}  // namespace swarmsight::planning

namespace swarmsight::planning {
namespace {

// Lossy link: random statuses are lost, delayed, duplicated or stale; the
// invariants hold in every cycle and nothing stays active forever.
TEST(YawPlanner, KeepsItsInvariantsOnALossyLink) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> U(0.0, 1.0), X(0.0, 9.0), Y(-kPi, kPi), V(0.02, 0.2);
  std::vector<DroneInput> d;
  std::vector<double> var;
  for (DroneId i = 1; i <= 30; ++i) {
    d.push_back(drone(i, X(rng), X(rng), Y(rng) * 180 / kPi));
    var.push_back(V(rng));
  }
  const auto P = independent(var);
  YawPlanner sut({}, 7, 3);
  std::vector<std::pair<double, TaskStatus>> in_flight;  // (arrival time, status)
  double t = 0.0;
  for (int cycle = 0; cycle < 2000; ++cycle, t += 0.1) {
    for (auto& x : d) x.yaw = wrap_angle(x.yaw + 0.05 * (U(rng) - 0.5));
    for (const auto& task : sut.plan(t, d, P)) {
      // The observer answers ACCEPTED (or REJECTED) and later DONE/ABORTED; each
      // message is lost with 30%, delayed up to 0.5 s, duplicated with 10%.
      const bool reject = U(rng) < 0.3;
      const double t_end = t + 0.1 + task.turn_time + task.hold_time;
      const std::vector<std::pair<double, TaskStatus>> msgs = {
          {t + 0.05, status_of(task, reject ? TaskState::kRejected : TaskState::kAccepted,
                               reject ? TaskReason::kSafety : TaskReason::kNone)},
          {t_end, status_of(task, U(rng) < 0.8 ? TaskState::kDone : TaskState::kAborted)}};
      for (std::size_t k = 0; k < (reject ? 1u : 2u); ++k) {
        if (U(rng) < 0.3) continue;
        in_flight.push_back({msgs[k].first + 0.5 * U(rng), msgs[k].second});
        if (U(rng) < 0.1) in_flight.push_back({msgs[k].first + 0.6, msgs[k].second});
      }
      if (U(rng) < 0.05) {
        auto stale = msgs[0].second;
        stale.leader_term = 2;
        in_flight.push_back({t + 0.1, stale});
      }
    }
    for (std::size_t k = 0; k < in_flight.size();) {
      if (in_flight[k].first <= t) {
        sut.on_status(t, in_flight[k].second);
        in_flight[k] = in_flight.back();
        in_flight.pop_back();
      } else {
        ++k;
      }
    }
    // Invariants: one task per observer, one per pair, none older than its deadline.
    std::set<DroneId> observers;
    std::set<std::pair<DroneId, DroneId>> pairs;
    for (const auto& a : sut.active_tasks()) {
      EXPECT_TRUE(observers.insert(a.task.observer_id).second) << "cycle " << cycle;
      EXPECT_TRUE(pairs.insert(std::minmax(a.task.observer_id, a.task.target_id)).second);
      EXPECT_LE(t - a.t_sent, a.task.turn_time + a.task.hold_time + 1.0 + 1.0 + 0.11);
    }
  }
  EXPECT_GT(sut.counters().done, 100u);
  EXPECT_GT(sut.counters().timeouts_no_ack + sut.counters().timeouts_no_result, 10u);
  EXPECT_GT(sut.counters().status_stale_term, 0u);
  EXPECT_GT(sut.counters().status_duplicate + sut.counters().status_unknown_task, 0u);
}

}  // namespace
}  // namespace swarmsight::planning

namespace swarmsight::planning {
namespace {

// The per-drone heap selection serves exactly the order of a full sort.
TEST(YawPlanner, ServesCandidatesInTheOrderOfAFullSortGreedy) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> U(0.0, 8.0), Y(-kPi, kPi), V(0.01, 0.3);
  std::vector<DroneInput> d;
  std::vector<double> var;
  for (DroneId i = 0; i < 60; ++i) {
    d.push_back(drone(100 - i, U(rng), U(rng), Y(rng) * 180 / kPi));  // ids not in list order
    var.push_back(V(rng));
  }
  const PlannerParams p;
  const double s = chi2_quantile(p.ellipse_probability, 2);
  struct C {
    double tr;
    std::uint64_t key;
    std::size_t i, j;
  };
  std::vector<C> cand;
  for (std::size_t i = 0; i < d.size(); ++i)
    for (std::size_t j = i + 1; j < d.size(); ++j) {
      const double tr = 3.0 * (var[i] + var[j]);
      const double dist = (d[i].p_W - d[j].p_W).norm();
      const double margin = std::min(p.range_sigma * std::sqrt(var[i] + var[j]), p.range_margin_max);
      const auto a = std::min(d[i].id, d[j].id), b = std::max(d[i].id, d[j].id);
      if (tr >= p.threshold && dist - margin <= p.sensing_range)
        cand.push_back({tr, (std::uint64_t(a) << 32) | b, i, j});
    }
  std::sort(cand.begin(), cand.end(),
            [](const C& x, const C& y) { return x.tr != y.tr ? x.tr > y.tr : x.key < y.key; });
  std::vector<char> busy(d.size(), 0);
  std::vector<std::pair<DroneId, DroneId>> expected;
  for (const C& c : cand) {
    if (busy[c.i] && busy[c.j]) continue;
    const Eigen::Matrix2d Cxy = (var[c.i] + var[c.j]) * Eigen::Matrix2d::Identity();
    const double ai = busy[c.i] ? 1e9
                                : std::abs(solve_yaw(d[c.i].p_W.head<2>(), d[c.i].yaw,
                                                     d[c.j].p_W.head<2>(), Cxy, s, p.horizontal_fov)
                                               .delta);
    const double aj = busy[c.j] ? 1e9
                                : std::abs(solve_yaw(d[c.j].p_W.head<2>(), d[c.j].yaw,
                                                     d[c.i].p_W.head<2>(), Cxy, s, p.horizontal_fov)
                                               .delta);
    const bool i_obs = ai < aj || (ai == aj && d[c.i].id < d[c.j].id);
    busy[i_obs ? c.i : c.j] = 1;
    expected.emplace_back(d[i_obs ? c.i : c.j].id, d[i_obs ? c.j : c.i].id);
  }
  YawPlanner sut(p, 7, 3);
  const auto tasks = sut.plan(0.0, d, independent(var));
  ASSERT_EQ(tasks.size(), expected.size());
  ASSERT_GT(tasks.size(), 20u);
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    EXPECT_EQ(tasks[k].observer_id, expected[k].first) << k;
    EXPECT_EQ(tasks[k].target_id, expected[k].second) << k;
  }
}

}  // namespace
}  // namespace swarmsight::planning

namespace swarmsight::planning {
namespace {

TEST(PlannerParams, LoadFromYamlAndRejectAnUnknownKey) {
  const auto p = params::load<PlannerParams>(YAML::Load("threshold: 0.35\npair_cooldown: 6"), "yaw_planner");
  EXPECT_DOUBLE_EQ(p.threshold, 0.35);
  EXPECT_DOUBLE_EQ(p.pair_cooldown, 6.0);
  try {
    params::load<PlannerParams>(YAML::Load("treshold: 0.35"), "yaw_planner");
    FAIL() << "no error";
  } catch (const params::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("yaw_planner: unknown parameter 'treshold'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace swarmsight::planning
