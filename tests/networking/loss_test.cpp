// The drift filter over lossy links: 4 drone containers (leader_election,
// drift_estimator, localization_corrector) and the world (states 20 Hz,
// detection frames 4 Hz), every participant (the drones' and the test's one,
// which is world and observer) dropping `loss` % of its outgoing UDP datagrams
// at random (Fast DDS test transport, dds.loss_percent).
//
// Data sharing cannot bypass the injected loss here: Fast DDS 2.9 uses it
// automatically only for bounded types, and every /swarm type has a string
// (header.frame_id) or a sequence; the test also checks that the observer
// receives fewer states than were sent at high loss.
//
// Checked at 0/10/30/50% (short: 10 s of flight, stress: 60 s): every drift
// estimate finite with a sane covariance, the relative drift of line
// neighbours tracked (error bound below the true relative drift a VIO-only
// estimate would have), every drone keeps receiving drift estimates, the
// leader keeps fusing, its waiting detection frames stay bounded.
#include <cstdio>

#include "swarm_fixture.hpp"

#ifndef NET_STRESS
#define NET_STRESS 0
#endif

namespace swarmsight::testing::net {
namespace {

// [s] with detections. The short run was 7 s: in one full-suite run (2 busy
// cores) its 4 s after settling held only 5 complete estimates at 30% loss
// and the "> 5" below failed. The leader sends drift only when it is news
// (DriftSendPolicy: > 1 cm, or the 1 s refresh), typically ~20 in those 4 s;
// why that run had so few is not known. 10 s give 7 s after settling: 25-39
// complete estimates in two runs, and never fewer than one a second.
constexpr double kFlightS = NET_STRESS ? 60.0 : 10.0;
constexpr double kSettleS = 3.0;  // [s] after the first detections the estimate must track
// [m] vs a true relative drift of > 0.3 m (short) / ~3 m (stress) at the end.
// The filter's random walk follows the flight's linear drift with a lag that
// grows with it: measured max 0.12-0.21 m (short) and 0.23-0.25 m (60 s).
constexpr double kMaxRelErrorM = NET_STRESS ? 0.3 : 0.25;

// The stress build gets its own suite name so the ctest names do not collide.
#if NET_STRESS
#define Loss LossStress
#endif
class Loss : public SwarmTest, public ::testing::WithParamInterface<int> {};

TEST_P(Loss, FilterTracksAndEveryDroneGetsDrift) {
  const int loss = GetParam();
  // The test's one participant (world + observer) is as lossy as the drones.
  runtime::DdsConfig lossy;
  lossy.loss_percent = loss;
  lossy.loss_seed = 1007;
  start_swarm(4, swarm_config(loss, 7, "", "  - component: swarm_monitor\n"), lossy);
  // Discovery at 50% takes 10 to 40 s: each lost endpoint-discovery datagram
  // costs Fast DDS's fixed 1 s builtin heartbeat (docs/networking.md).
  const auto discovery = loss >= 50 ? 45s : 20s;
  const auto leader = wait_leader(4, discovery);
  ASSERT_TRUE(leader) << "no leader with 4 members at " << loss << "% loss";
  const uint32_t L = leader->leader_id();
  // VIO drift starts with the detections (below): the drones join the
  // leader's filter at the first state it receives, with drift 0 and
  // variance 0, and under loss that can be many seconds after the world
  // started (a late-matched /swarm/states reader: issue 17, docs/networking.md).
  start_world(7, /*frames=*/false, /*on_observer=*/true, /*drift=*/false);
  // Fully operational: every drone has accepted a drift estimate and the
  // observer has one. Endpoint discovery is reliable but slow under loss (Fast
  // DDS's builtin EDP writers heartbeat once per second, fixed in 2.9).
  const auto t_world = Clock::now();
  double t_joined = -1.0;  // [s] after the world started: the leader's filter has all 4 drones
  ASSERT_TRUE(wait_until(
      [&] {
        if (t_joined < 0.0 && status_->get(L, "drift_estimator", "filter_drones") >= 4)
          t_joined = std::chrono::duration<double>(Clock::now() - t_world).count();
        for (uint32_t id : ids_)
          if (status_->get(id, "localization_corrector", "drifts_accepted") == 0) return false;
        return drift_->count() > 0;
      },
      discovery + 5s))
      << "not every drone receives drift estimates at " << loss << "% loss: accepted "
      << status_->get(1, "localization_corrector", "drifts_accepted") << "/"
      << status_->get(2, "localization_corrector", "drifts_accepted") << "/"
      << status_->get(3, "localization_corrector", "drifts_accepted") << "/"
      << status_->get(4, "localization_corrector", "drifts_accepted") << ", observer " << drift_->count()
      << ", world states sent " << world_->states_sent();
  const double t_operational = std::chrono::duration<double>(Clock::now() - t_world).count();
  // Detection frames from now on: the detection readers have matched (frames
  // sent while endpoint discovery is still recovering from losses would be
  // delivered in a late burst, older than the leader's pose history).
  world_->start_drift();
  world_->auto_frames = true;
  const auto t0 = Clock::now();

  // Every drone's localization_corrector accepts drift estimates during the run.
  std::map<uint32_t, uint64_t> accepted_mid;
  ASSERT_TRUE(wait_until([&] { return Clock::now() - t0 > std::chrono::duration<double>(kFlightS / 2); },
                         std::chrono::milliseconds(static_cast<int>(kFlightS * 1000))));
  for (uint32_t id : ids_) accepted_mid[id] = status_->get(id, "localization_corrector", "drifts_accepted");
  ASSERT_TRUE(wait_until([&] { return Clock::now() - t0 > std::chrono::duration<double>(kFlightS); },
                         std::chrono::milliseconds(static_cast<int>(kFlightS * 1000))));
  world_->stop();

  // The estimates: finite, sane covariance, tracking after the settling time.
  const auto drifts = drift_->samples();
  ASSERT_FALSE(drifts.empty());
  size_t checked = 0, leaders_seen = 0;
  double worst = 0.0, sum_sq = 0.0, truth = 0.0, t_worst = 0.0;
  std::set<std::pair<uint32_t, uint64_t>> terms;
  for (const auto& s : drifts) {
    terms.insert({s.msg.leader_id(), s.msg.leader_term()});
    const auto c = check_estimate(s.msg, world_->flight());
    ASSERT_TRUE(c.finite) << "NaN/Inf in drift estimate seq " << s.msg.seq();
    ASSERT_TRUE(c.covariance_ok) << "bad covariance in drift estimate seq " << s.msg.seq();
    if (s.received - t0 < std::chrono::duration<double>(kSettleS) || c.drones < 4) continue;
    ++checked;
    if (c.max_rel_error > worst) t_worst = std::chrono::duration<double>(s.received - t0).count();
    worst = std::max(worst, c.max_rel_error);
    sum_sq += c.max_rel_error * c.max_rel_error;
    truth = std::max(truth, c.max_rel_truth);
  }
  leaders_seen = terms.size();
  std::printf("%d%% loss: %zu complete estimates after settling, worst relative error %.3f m at %.1f s\n", loss,
              checked, worst, t_worst);
  ASSERT_GT(checked, 5u) << "too few complete estimates after settling";
  EXPECT_LT(worst, kMaxRelErrorM) << "the filter stopped tracking the relative drift at " << loss << "% loss";
  EXPECT_GT(truth, 1.2 * kMaxRelErrorM) << "the flight's drift is too small for the bound to mean anything";

  // Every drone received drift estimates in the second half of the run.
  for (uint32_t id : ids_) {
    const uint64_t end = status_->get(id, "localization_corrector", "drifts_accepted");
    EXPECT_GT(end, accepted_mid[id]) << "drone " << id << " got no drift in the second half";
  }
  const uint64_t applied = status_->get(L, "drift_estimator", "updates_applied");
  const uint64_t pending = status_->get(L, "drift_estimator", "pending_frames");
  EXPECT_GT(applied, static_cast<uint64_t>(kFlightS)) << "the leader hardly fused anything";
  EXPECT_LE(pending, 64u);

  // The loss is real: the drones' swarm_monitors miss about `loss` % of the
  // world's states (sequence gaps).
  uint64_t recv = 0, lost = 0;
  for (uint32_t by : ids_)
    for (uint32_t id : ids_) {
      recv += status_->get(by, "swarm_monitor", "drone_" + std::to_string(id) + ".received");
      lost += status_->get(by, "swarm_monitor", "drone_" + std::to_string(id) + ".lost");
    }
  const double heard = static_cast<double>(recv) / static_cast<double>(std::max<uint64_t>(1, recv + lost));
  EXPECT_NEAR(heard, 1.0 - loss / 100.0, 0.05) << "injected loss did not act on /swarm/states";
  std::printf(
      "LOSS %d%%: leader %u, %zu (leader, term) pair(s) seen, %zu drift estimates received (%zu checked), "
      "relative drift error max %.3f m (%.1f s after the first detections) rms %.3f m (true relative drift up to "
      "%.2f m), leader updates applied %llu of %llu frames sent, pending frames %llu, states heard by the monitors "
      "%.2f, all drones in the leader's filter %.1f s and operational %.1f s after the world started\n",
      loss, L, leaders_seen, drifts.size(), checked, worst, t_worst, std::sqrt(sum_sq / checked), truth,
      static_cast<unsigned long long>(applied), static_cast<unsigned long long>(world_->frames_sent()),
      static_cast<unsigned long long>(pending), heard, t_joined, t_operational);
  for (uint32_t id : ids_) {
    std::printf("  drone %u: drifts accepted %llu", id,
                static_cast<unsigned long long>(status_->get(id, "localization_corrector", "drifts_accepted")));
    for (const auto& [k, v] : status_->all(id, "drift_estimator"))
      if (k.rfind("drop.", 0) == 0) std::printf(", %s=%llu", k.c_str(), static_cast<unsigned long long>(v));
    std::printf("\n");
  }
}

// Short: 10 and 30% (each ~10-20 s); stress: 0 (the reference), 10, 30, 50%.
// 50% is stress-only: endpoint discovery alone takes 10-40 s there.
#if NET_STRESS
INSTANTIATE_TEST_SUITE_P(Percent, Loss, ::testing::Values(0, 10, 30, 50),
#else
INSTANTIATE_TEST_SUITE_P(Percent, Loss, ::testing::Values(10, 30),
#endif
                         [](const auto& info) { return "loss" + std::to_string(info.param); });

}  // namespace
}  // namespace swarmsight::testing::net
