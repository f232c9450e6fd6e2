#include "swarmsight/sim/start_gate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace swarmsight::sim {
namespace {

using ::testing::HasSubstr;

StatusRecord rec(uint32_t id, const std::string& comp, bool active,
                 std::vector<std::pair<std::string, uint64_t>> counters) {
  return {id, comp, active, std::move(counters)};
}

/// Feeds the records of a swarm of n drones that is fully up, leader `L`, term 3.
void feed_operational(StartGate& g, uint32_t n, uint32_t L, bool active_mode, uint64_t detection_writers = 1) {
  for (uint32_t i = 0; i < n; ++i) {
    g.on_status(rec(i, "leader_election", false, {{"has_leader", 1}, {"leader_id", L}, {"term", 3}}));
    g.on_status(rec(i, "localization_corrector", false, {{"drifts_accepted", 2}}));
    if (active_mode)
      g.on_status(rec(i, "observation_executor", false,
                      {{"matched_writers:/swarm/observation_tasks", 1}, {"matched_readers:/swarm/task_status", 1}}));
  }
  g.on_status(rec(L, "drift_estimator", true,
                  {{"filter_drones", n},
                   {"matched_writers:/swarm/states", n},
                   {"matched_writers:/swarm/detections", detection_writers},
                   {"matched_readers:/swarm/drift", n}}));
  if (active_mode)
    g.on_status(rec(L, "yaw_planner", true,
                    {{"matched_readers:/swarm/observation_tasks", n}, {"matched_writers:/swarm/task_status", n}}));
}

TEST(StartGate, OperationalOnceEveryDroneFollowsOneLeaderWithAFullFilter) {
  StartGate sut({3, "active", false, true, 60.0});
  std::string why;
  EXPECT_EQ(sut.evaluate(0.0, true, why), StartGate::Verdict::kWaiting);
  EXPECT_THAT(why, HasSubstr("drone_0 has no leader"));
  feed_operational(sut, 3, 1, true);
  EXPECT_EQ(sut.evaluate(1.0, true, why), StartGate::Verdict::kOperational);
  EXPECT_TRUE(why.empty());
}

TEST(StartGate, WaitsWhileTheSimulatorsReadersHaveNotMatched) {
  StartGate sut({2, "passive", false, true, 60.0});
  feed_operational(sut, 2, 0, false);
  std::string why;
  EXPECT_EQ(sut.evaluate(0.0, false, why), StartGate::Verdict::kWaiting);
  EXPECT_THAT(why, HasSubstr("readers"));
}

TEST(StartGate, DronesThatDisagreeOnTheTermAreNotOperational) {
  StartGate sut({2, "passive", false, true, 60.0});
  feed_operational(sut, 2, 0, false);
  sut.on_status(rec(1, "leader_election", false, {{"has_leader", 1}, {"leader_id", 0}, {"term", 4}}));
  std::string missing;
  EXPECT_FALSE(sut.swarm_ready(missing));
  EXPECT_THAT(missing, HasSubstr("disagree"));
}

TEST(StartGate, NamesEachMissingCountWithItsValueAndWant) {
  StartGate sut({2, "passive", false, true, 60.0});
  feed_operational(sut, 2, 0, false);
  sut.on_status(rec(0, "drift_estimator", true, {{"filter_drones", 1}}));  // a newer record: one drone only
  std::string missing;
  EXPECT_FALSE(sut.swarm_ready(missing));
  EXPECT_THAT(missing, HasSubstr("drone_0 drift_estimator filter_drones 1/2"));
}

TEST(StartGate, RenderedPerceptionWaitsForOneDetectionWriterPerDrone) {
  StartGate sut({3, "passive", true, true, 60.0});
  feed_operational(sut, 3, 2, false, /*detection_writers=*/1);
  std::string missing;
  EXPECT_FALSE(sut.swarm_ready(missing));
  EXPECT_THAT(missing, HasSubstr("matched_writers:/swarm/detections 1/3"));
  feed_operational(sut, 3, 2, false, 3);
  EXPECT_TRUE(sut.swarm_ready(missing)) << missing;
}

TEST(StartGate, ActiveModeAlsoWaitsForTheTaskTopics) {
  StartGate sut({2, "active", false, true, 60.0});
  feed_operational(sut, 2, 0, /*active_mode=*/false);
  std::string missing;
  EXPECT_FALSE(sut.swarm_ready(missing));
  EXPECT_THAT(missing, HasSubstr("yaw_planner matched_readers:/swarm/observation_tasks ?/2"));
}

TEST(StartGate, AnInactiveLeaderFilterIsNotOperational) {
  StartGate sut({2, "passive", false, true, 60.0});
  feed_operational(sut, 2, 0, false);
  sut.on_status(rec(0, "drift_estimator", false, {}));
  std::string missing;
  EXPECT_FALSE(sut.swarm_ready(missing));
  EXPECT_THAT(missing, HasSubstr("drone_0 drift_estimator not active yet"));
}

TEST(StartGate, TimesOutAfterTheTimeoutFromTheFirstEvaluation) {
  StartGate sut({2, "passive", false, true, 5.0});
  std::string why;
  EXPECT_EQ(sut.evaluate(100.0, true, why), StartGate::Verdict::kWaiting);
  EXPECT_EQ(sut.evaluate(104.9, true, why), StartGate::Verdict::kWaiting);
  EXPECT_EQ(sut.evaluate(105.1, true, why), StartGate::Verdict::kTimedOut);
  EXPECT_THAT(why, HasSubstr("has no leader"));
  EXPECT_NEAR(sut.waited(105.1), 5.1, 1e-9);
}

TEST(StartGate, VioModeAndNoWaitNeedOnlyTheReaders) {
  std::string why;
  StartGate vio({2, "vio", false, true, 60.0});
  EXPECT_EQ(vio.evaluate(0.0, true, why), StartGate::Verdict::kOperational);
  StartGate nowait({2, "active", false, false, 60.0});
  EXPECT_EQ(nowait.evaluate(0.0, true, why), StartGate::Verdict::kOperational);
  EXPECT_EQ(nowait.evaluate(0.0, false, why), StartGate::Verdict::kWaiting);
}

TEST(StartGate, CountersOfARecordUpdateKeyByKey) {
  StartGate sut({1, "passive", false, true, 60.0});
  sut.on_status(rec(0, "leader_election", false, {{"has_leader", 1}, {"term", 2}}));
  sut.on_status(rec(0, "leader_election", false, {{"term", 5}}));
  EXPECT_EQ(sut.counter(0, "leader_election", "has_leader"), 1u);
  EXPECT_EQ(sut.counter(0, "leader_election", "term"), 5u);
  EXPECT_FALSE(sut.counter(0, "leader_election", "leader_id").has_value());
  EXPECT_FALSE(sut.counter(9, "leader_election", "term").has_value());
}

}  // namespace
}  // namespace swarmsight::sim
