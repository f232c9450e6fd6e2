#include "swarmsight/sim/flight_runner.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace swarmsight::sim {
namespace {

TEST(FlightRunner, FliesTheWholeLine4CorridorOnVio) {
  SimWorld world(load_scenario_file(testing::scenario_path("line4")));
  const ModeReport sut = run_flight(world, "vio");
  EXPECT_GE(world.reference().s, 100.0);
  EXPECT_NEAR(world.time(), 100.0 + 1.0 / 1.5, 0.2);
  const auto& m = sut.summary;
  EXPECT_EQ(m.samples, static_cast<std::size_t>(std::floor(world.time() * 10.0 + 1e-9)) + 1);
  EXPECT_NEAR(m.path_length_m[0], 100.0, 3.0);
  EXPECT_EQ(m.collisions_drone_tree, 0);
  // VIO drift grows with distance: the final RPE is well above the early one.
  EXPECT_GT(m.rpe_paper_final, 2.0);
  EXPECT_GT(m.rpe_paper_final, 3.0 * sut.rpe[100].rpe_paper);
  EXPECT_EQ(sut.rpe.front().rpe_paper, 0.0);
}

TEST(FlightRunner, OracleCorrectionKeepsRpeAndFormationSmall) {
  // What a perfect drift filter would achieve: d̂ = true drift.
  SimWorld world(load_scenario_file(testing::scenario_path("line4")));
  FlightLoop loop;
  loop.on_step = [](SimWorld& w) {
    for (std::size_t i = 0; i < w.num_drones(); ++i) w.set_drift_estimate(static_cast<int>(i), w.true_drift(i));
  };
  const ModeReport sut = run_flight(world, "oracle", loop);
  EXPECT_LT(sut.summary.rpe_paper_final, 0.1);
  EXPECT_LT(sut.summary.formation_error_max_m, 0.1);
  EXPECT_GT(sut.summary.min_separation_m, 1.8);
  EXPECT_EQ(sut.summary.collisions(), 0);
}

TEST(FlightRunner, IsBitIdenticalForTheSameSeed) {
  const Scenario s = load_scenario(YAML::Load("{drones: 4, seed: 5, flight: {distance: 20}}"), "<test>");
  SimWorld a(s), b(s);
  const ModeReport ra = run_flight(a, "vio"), rb = run_flight(b, "vio");
  ASSERT_EQ(ra.rpe.size(), rb.rpe.size());
  for (std::size_t k = 0; k < ra.rpe.size(); ++k) ASSERT_EQ(ra.rpe[k].rpe_paper, rb.rpe[k].rpe_paper);
  EXPECT_EQ(ra.summary.rmse_m, rb.summary.rmse_m);
}

TEST(FlightRunner, SameSeedGivesAByteIdenticalReport) {
  const Scenario s = load_scenario(YAML::Load("{name: r, drones: 3, seed: 9, flight: {distance: 15}}"), "<test>");
  auto report = [&]() {
    SimWorld w(s);
    ReportInput in;
    in.scenario = s.name();
    in.drones = s.drones();
    in.seed = s.header.seed;
    in.duration_s = w.time();
    in.modes.push_back(run_flight(w, "vio"));
    in.distance_m = w.reference().s;
    return report_json(in).dump(2) + rpe_csv(in) + summary_markdown(in);
  };
  EXPECT_EQ(report(), report());
}

TEST(FlightRunner, StopsWhenAskedTo) {
  SimWorld world(load_scenario_file(testing::scenario_path("line4")));
  FlightLoop loop;
  loop.stop = [](const SimWorld& w) { return w.time() >= 3.0; };
  const ModeReport sut = run_flight(world, "vio", loop);
  EXPECT_NEAR(world.time(), 3.0, 1e-9);
  EXPECT_EQ(sut.summary.samples, 31u);
}

TEST(FlightRunner, FliesTheXAndSwarmScenariosToTheEnd) {
  for (const char* name : {"x5", "swarm100"}) {
    Scenario s = load_scenario_file(testing::scenario_path(name));
    s.flight.distance = 15.0;  // short: the full flights are in the stress label
    SimWorld world(s);
    const ModeReport sut = run_flight(world, "vio");
    EXPECT_TRUE(world.finished()) << name;
    EXPECT_EQ(sut.summary.rmse_m.size(), static_cast<std::size_t>(s.drones())) << name;
    EXPECT_EQ(sut.summary.collisions_drone_tree, 0) << name;
  }
}

}  // namespace
}  // namespace swarmsight::sim
