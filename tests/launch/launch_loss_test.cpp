// `swarmsight launch --dds-loss`: a launched flight (sim container + one
// container per drone, real Fast DDS on loopback) where every participant
// drops a share of its outgoing datagrams (the test UDPv4 transport, seeded;
// discovery included). Issue 7: at 30% loss the filter keeps working, no
// task is stuck, and line4 active's RPE stays within 1.5x of the loss-free
// run (the mean over the flight: see the stress test).
//
// Default build (label integration): test_line4_short active at 30% and 50%
// loss. LAUNCH_LOSS_STRESS (label stress, minutes): the full 100 m line4
// active without loss and at 10, 30 and 50% loss, same seed, compared.
// world_sim starts each flight once the swarm is operational (its pre-flight),
// so the loss costs start-up time, not the start of the flight.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace swarmsight::testing {
namespace {

using namespace std::chrono_literals;

struct LaunchRun {
  int rc = 999;  ///< the launcher's exit code (999: still running at the deadline)
  std::string log;
  nlohmann::json report;
};

/// One `swarmsight launch` of `scenario` in active mode, in its own domain.
LaunchRun launch_active(const std::string& scenario, double loss_percent, double speed, std::chrono::seconds deadline) {
  const std::string dir = temp_dir(std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                                   "_loss" + std::to_string(static_cast<int>(loss_percent)));
  const std::string out = dir + "/out";
  runtime::ProcessGroup group;
  // --fidelity ideal: a transport test; with the realistic default the forward
  // 5 m camera map rejects (nearly) every task and no detection happens
  // (docs/experiments.md, issue 14), which would leave nothing to measure here.
  const size_t l = group.spawn(
      "launch",
      {swarmsight_binary(), "launch", source_dir() + "/config/scenarios/" + scenario, "--mode", "active", "--seed", "1",
       "--speed", std::to_string(speed), "--dds-loss", std::to_string(loss_percent), "--dds-loss-seed", "3", "--out",
       out, "--domain", std::to_string(unique_domain()), "--fidelity", "ideal"},
      {}, dir + "/launch.log");
  LaunchRun r;
  if (wait_until([&] {
        group.poll();
        return !group.children()[l].running;
      }, deadline, 100ms)) {
    const auto& c = group.children()[l];
    r.rc = c.term_signal ? -c.term_signal : c.exit_code;
  }
  group.stop_all(std::chrono::seconds(5));
  runtime::clean_stale_shm();
  r.log = read_file(dir + "/launch.log");
  if (std::filesystem::exists(out + "/report.json")) r.report = nlohmann::json::parse(read_file(out + "/report.json"));
  return r;
}

/// What every lossy launched flight must show: it ended normally, the loss
/// was on, the filter used detections, tasks ended, nothing collided and no
/// task was left without a final status that the planner had not given up.
void expect_healthy(const LaunchRun& r, double loss_percent) {
  ASSERT_EQ(r.rc, 0) << r.log;
  ASSERT_TRUE(r.report.is_object()) << r.log;
  EXPECT_TRUE(r.report["failures"].empty()) << r.report["failures"].dump();
  EXPECT_DOUBLE_EQ(r.report["launch"]["dds_loss_percent"].get<double>(), loss_percent);
  const auto& a = r.report["modes"]["active"];
  EXPECT_GT(a["detections_used"].get<int>(), 0) << r.log;
  EXPECT_GT(a["tasks"]["sent"].get<int>(), 0) << r.log;
  EXPECT_GT(a["tasks"]["completed"].get<int>(), 0) << a["tasks"].dump();
  EXPECT_EQ(a["collisions"].get<int>(), 0);
  ASSERT_TRUE(a.contains("task_closure")) << a.dump();
  EXPECT_EQ(a["task_closure"]["unresolved"].get<int>(), 0) << a["task_closure"].dump() << " " << a["tasks"].dump();
  EXPECT_TRUE(std::isfinite(a["rpe_paper_final"].get<double>()));
}

#ifndef LAUNCH_LOSS_STRESS

class LaunchLoss : public ::testing::TestWithParam<double> {};

TEST_P(LaunchLoss, ShortLine4ActiveStaysHealthy) {
  const double loss = GetParam();
  const LaunchRun r = launch_active("test_line4_short.yaml", loss, 4.0, 150s);
  expect_healthy(r, loss);
  const auto& a = r.report["modes"]["active"];
  std::printf("%.0f%% loss, test_line4_short active: swarm operational after %.1f s, final RPE %.3f m, tasks %s, "
              "closure %s, wall %.1f s\n",
              loss, a["world_sim"]["preflight_wall_s"].get<double>(), a["rpe_paper_final"].get<double>(),
              a["tasks"].dump().c_str(), a["task_closure"].dump().c_str(),
              r.report["launch"]["total_wall_time_s"].get<double>());
}

// 30%: the bound; 50%: discovery takes ~20 s (the flight waits for it).
INSTANTIATE_TEST_SUITE_P(Percent, LaunchLoss, ::testing::Values(30.0, 50.0),
                         [](const auto& info) { return std::to_string(static_cast<int>(info.param)); });

#else

TEST(LaunchLossStress, Line4ActiveAt10To50PercentAndRpeAt30PercentWithin1p5xOfLossFree) {
  const LaunchRun clean = launch_active("line4.yaml", 0.0, 4.0, 400s);
  ASSERT_EQ(clean.rc, 0) << clean.log;
  EXPECT_TRUE(clean.report["failures"].empty()) << clean.report["failures"].dump();
  EXPECT_EQ(clean.report["modes"]["active"]["collisions"].get<int>(), 0);
  const auto& a0 = clean.report["modes"]["active"];
  const double mean0 = a0["rpe_paper_mean"], final0 = a0["rpe_paper_final"];
  std::printf("line4 active loss-free: RPE(paper) mean / final %.3f / %.3f m; tasks %s; wall %.1f s\n", mean0, final0,
              a0["tasks"].dump().c_str(), clean.report["launch"]["total_wall_time_s"].get<double>());
  for (const double loss : {10.0, 30.0, 50.0}) {
    SCOPED_TRACE(std::to_string(static_cast<int>(loss)) + "% loss");
    const LaunchRun lossy = launch_active("line4.yaml", loss, 4.0, 400s);
    expect_healthy(lossy, loss);
    if (!lossy.report.is_object()) continue;
    const auto& a = lossy.report["modes"]["active"];
    const double mean = a["rpe_paper_mean"], fin = a["rpe_paper_final"];
    std::printf("line4 active at %.0f%% loss: operational after %.1f s; RPE(paper) mean / final %.3f / %.3f m "
                "(ratios %.2f / %.2f); tasks %s; closure %s; wall %.1f s\n",
                loss, a["world_sim"]["preflight_wall_s"].get<double>(), mean, fin, mean / mean0, fin / final0,
                a["tasks"].dump().c_str(), a["task_closure"].dump().c_str(),
                lossy.report["launch"]["total_wall_time_s"].get<double>());
    // The bound is on the mean over the flight: the final sample is one
    // instant of an RPE that swings between ~1 and ~5 m within seconds on
    // line4 even without loss (docs/networking.md, "Loss in a launched flight").
    if (loss == 30.0) EXPECT_LE(mean, 1.5 * mean0) << "loss-free " << mean0 << " m, 30% loss " << mean << " m";
  }
}

#endif

}  // namespace
}  // namespace swarmsight::testing
