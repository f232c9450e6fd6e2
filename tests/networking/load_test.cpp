// 100 drones' states at 20 Hz (2000 samples/s) and 4 detection frames/s from
// the test process into ONE container running drift_estimator (leader) and
// swarm_monitor. Checked: every drone gets into the filter and the monitor,
// the container keeps up (the filter propagates nearly every state, the
// monitor's losses stay small, the newest drift estimate is fresh), drops do
// not grow without bound, and the container's resident memory does not grow
// over the steady phase (VmRSS at its start and end; an unbounded queue or a
// leak would grow it steadily).
//
// Short (default run): 10 s steady phase. Stress: 180 s.
#include "swarm_fixture.hpp"

#ifndef NET_STRESS
#define NET_STRESS 0
#endif

namespace swarmsight::testing::net {
namespace {

constexpr uint32_t kDrones = 100;
constexpr double kWarmupS = 4.0;
constexpr double kSteadyS = NET_STRESS ? 180.0 : 10.0;
constexpr double kMaxRssGrowthMiB = NET_STRESS ? 16.0 : 8.0;

#if NET_STRESS
#define Load LoadStress
#endif
class Load : public SwarmTest {};

TEST_F(Load, HundredDronesAtTwentyHertzIntoOneContainer) {
  const std::string cfg = write_config("load.yaml",
                                       "container: {leader: \"on\", status_period_s: 0.5}\n"
                                       "components:\n"
                                       "  - component: drift_estimator\n"
                                       "    params: {q_distance: [0.004, 0.004, 0.001], q_time: [1.0e-5, 1.0e-5, "
                                       "1.0e-6], capacity: 200}\n"
                                       "  - component: swarm_monitor\n");
  observer_ = std::make_unique<TestParticipant>("observer");
  drift_ = std::make_unique<Recorder<DriftEstimate>>(*observer_, runtime::topics::kDrift,
                                                     runtime::QosPreset::kReliableState);
  drift_->keep(false);
  std::mutex mu;
  std::optional<DriftEstimate> newest;
  double newest_lag = 0.0, worst_lag = 0.0;
  drift_->on_sample([&](Clock::time_point, const DriftEstimate& m) {
    std::lock_guard<std::mutex> l(mu);
    newest = m;
  });
  status_ = std::make_unique<StatusBoard>(*observer_);
  const size_t c = start_drone(1, cfg);
  const pid_t pid = group_.children()[c].pid;
  for (uint32_t id = 1; id <= kDrones; ++id) ids_.push_back(id);
  // The world starts once the container's reader is there (states are volatile).
  Injector<DroneState> probe(*observer_, runtime::topics::kStates, runtime::QosPreset::kState);
  ASSERT_TRUE(wait_until([&] { return probe.matched() >= 1; }, 15s));
  start_world();
  const auto t_world = Clock::now();

  auto snapshot_state = [&] {
    std::lock_guard<std::mutex> l(mu);
    return newest;
  };
  ASSERT_TRUE(wait_until([&] { return snapshot_state() && snapshot_state()->drifts().size() == kDrones; }, 15s))
      << "not every drone got into the filter";
  // Warm-up phase (pose histories fill to their capacity, buffers reach their size).
  const auto t_steady = t_world + std::chrono::milliseconds(static_cast<int>(kWarmupS * 1000));
  wait_until([&] { return Clock::now() >= t_steady; }, std::chrono::milliseconds(static_cast<int>(kWarmupS * 1000)));
  const double rss0 = runtime::resident_mib(pid);
  const uint64_t sent0 = world_->states_sent();
  auto monitor_total = [&](const char* what) {
    uint64_t s = 0;
    for (uint32_t id = 1; id <= kDrones; ++id)
      s += status_->get(1, "swarm_monitor", "drone_" + std::to_string(id) + "." + what);
    return s;
  };
  auto drops = [&] {
    uint64_t s = 0;
    for (const auto& [k, v] : status_->all(1, "drift_estimator"))
      if (k.rfind("drop.", 0) == 0) s += v;
    return s;
  };
  const uint64_t recv0 = monitor_total("received"), drops0 = drops();

  // Steady phase: sample RSS and the freshness of the newest drift estimate.
  std::vector<double> rss;
  const auto t_end = Clock::now() + std::chrono::milliseconds(static_cast<int>(kSteadyS * 1000));
  wait_until(
      [&] {
        rss.push_back(runtime::resident_mib(pid));
        if (const auto d = snapshot_state()) {
          newest_lag = wall_now() - runtime::from_msg_time(d->header().stamp());
          worst_lag = std::max(worst_lag, newest_lag);
        }
        return Clock::now() >= t_end;
      },
      std::chrono::milliseconds(static_cast<int>(kSteadyS * 1000) + 5000), 500ms);
  const double rss1 = runtime::resident_mib(pid);
  const uint64_t sent = world_->states_sent() - sent0;
  // Status is sampled every 0.5 s: let the last one arrive before reading.
  const uint64_t recv_target = monitor_total("received");
  ASSERT_TRUE(wait_until([&] { return monitor_total("received") > recv_target; }, 3s));
  world_->stop();
  const uint64_t recv = monitor_total("received") - recv0;
  const uint64_t lost = monitor_total("lost");
  const uint64_t dropped = drops() - drops0;
  const uint64_t pending = status_->get(1, "drift_estimator", "pending_frames");

  // The first half's and second half's RSS means: a steady growth shows in both
  // the total and the half-to-half difference.
  double first = 0, second = 0;
  for (size_t k = 0; k < rss.size(); ++k) (k < rss.size() / 2 ? first : second) += rss[k];
  first /= std::max<size_t>(1, rss.size() / 2);
  second /= std::max<size_t>(1, rss.size() - rss.size() / 2);
  std::printf(
      "LOAD %u drones x 20 Hz for %.0f s: states sent %llu, monitor received %llu (%.1f%%), monitor losses %llu, "
      "estimator drops %llu, pending frames %llu, RSS %.1f -> %.1f MiB (half means %.1f / %.1f), newest drift lag "
      "%.3f s (worst %.3f s)\n",
      kDrones, kSteadyS, static_cast<unsigned long long>(sent), static_cast<unsigned long long>(recv),
      100.0 * recv / std::max<uint64_t>(1, sent), static_cast<unsigned long long>(lost),
      static_cast<unsigned long long>(dropped), static_cast<unsigned long long>(pending), rss0, rss1, first, second,
      newest_lag, worst_lag);

  EXPECT_EQ(snapshot_state()->drifts().size(), kDrones);
  EXPECT_GT(static_cast<double>(recv), 0.9 * static_cast<double>(sent)) << "the container does not keep up";
  EXPECT_LT(static_cast<double>(dropped), 0.01 * static_cast<double>(sent)) << "drops grow with the load";
  EXPECT_LE(pending, 64u);
  EXPECT_LT(worst_lag, 1.0) << "the drift estimates fall behind";
  EXPECT_LT(rss1 - rss0, kMaxRssGrowthMiB) << "resident memory grows under steady load";
  EXPECT_LT(second - first, kMaxRssGrowthMiB / 2);
}

}  // namespace
}  // namespace swarmsight::testing::net
