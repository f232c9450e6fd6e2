// Faults mid-flight with the filter running (states and detections flowing):
//  * kill -9 of the leader: a new leader is active within 3 s, and its first
//    drift estimate continues the old one (imported from the last transient-
//    local snapshot: no reset to the zero prior), then it fuses again;
//  * kill -9 and restart of a follower: the leader and its term stay, the
//    others' estimates do not jump, the restarted drone gets drift again.
#include <algorithm>

#include "swarm_fixture.hpp"

namespace swarmsight::testing::net {
namespace {

/// Largest per-drone difference of drift [m] and of covariance diagonal [m^2]
/// between two estimates (over the drones in both).
std::pair<double, double> difference(const DriftEstimate& a, const DriftEstimate& b) {
  double dx = 0.0, dp = 0.0;
  for (const auto& x : a.drifts())
    for (const auto& y : b.drifts())
      if (x.drone_id() == y.drone_id()) {
        dx = std::max({dx, std::abs(x.drift().x() - y.drift().x()), std::abs(x.drift().y() - y.drift().y()),
                       std::abs(x.drift().z() - y.drift().z())});
        for (int k : {0, 4, 8}) dp = std::max(dp, std::abs(x.covariance()[k] - y.covariance()[k]));
      }
  return {dx, dp};
}

double max_abs_drift(const DriftEstimate& m) {
  double r = 0.0;
  for (const auto& d : m.drifts())
    r = std::max({r, std::abs(d.drift().x()), std::abs(d.drift().y()), std::abs(d.drift().z())});
  return r;
}

/// Largest |drift| difference between an estimate and a snapshot's drift vector.
double difference(const DriftEstimate& a, const FilterSnapshot& s) {
  double dx = 0.0;
  for (const auto& x : a.drifts())
    for (size_t k = 0; k < s.drone_ids().size(); ++k)
      if (s.drone_ids()[k] == x.drone_id() && s.drift().size() >= 3 * k + 3)
        dx = std::max({dx, std::abs(x.drift().x() - s.drift()[3 * k]), std::abs(x.drift().y() - s.drift()[3 * k + 1]),
                       std::abs(x.drift().z() - s.drift()[3 * k + 2])});
  return dx;
}

class Failover : public SwarmTest {};

TEST_F(Failover, KillNineOfTheLeaderMidFlightNewLeaderWithinThreeSecondsNoFilterReset) {
  start_swarm(4, swarm_config());
  const auto first = wait_leader(4, 20s);
  ASSERT_TRUE(first);
  const uint32_t L = first->leader_id();
  const uint64_t term = first->term();
  start_world();
  // Fly until the filter has fused for a while and has a snapshot with updates.
  ASSERT_TRUE(wait_until(
      [&] {
        const auto d = last_drift();
        const auto s = snapshots_->samples();
        return d && d->drifts().size() == 4 && max_abs_drift(*d) > 0.1 && !s.empty() && s.back().msg.counters()[0] > 10;
      },
      20s))
      << "the filter did not get going";

  const DriftEstimate before = *last_drift();
  const auto t_kill = Clock::now();
  kill9(L);
  world_->set_alive(L, false);  // a dead drone sends no states and observes nothing

  std::optional<LeaderState> next;
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& s : leader_->samples())
          if (s.msg.term() > term && s.msg.leader_id() != L) {
            next = s.msg;
            return true;
          }
        return false;
      },
      10s))
      << "no new leader";
  double t_leader = 0.0, t_drift = 0.0;
  for (const auto& s : leader_->samples())
    if (s.msg.term() > term) {
      t_leader = std::chrono::duration<double>(s.received - t_kill).count();
      break;
    }
  std::optional<DriftEstimate> resumed;
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& s : drift_->samples())
          if (s.msg.leader_term() > term) {
            resumed = s.msg;
            t_drift = std::chrono::duration<double>(s.received - t_kill).count();
            return true;
          }
        return false;
      },
      5s))
      << "the new leader publishes no drift";
  // The old leader's last snapshot before the kill.
  std::optional<FilterSnapshot> snap;
  for (const auto& s : snapshots_->samples())
    if (s.msg.leader_term() == term && s.received <= t_kill) snap = s.msg;
  ASSERT_TRUE(snap);

  std::printf("failover: kill -9 of leader %u -> leader %u term %llu announced after %.2f s, first drift after %.2f s\n",
              L, next->leader_id(), static_cast<unsigned long long>(next->term()), t_leader, t_drift);
  EXPECT_LT(t_leader, 3.0);
  EXPECT_LT(t_drift, 3.0);
  EXPECT_EQ(resumed->drifts().size(), 4u) << "the dead leader's row must stay in the filter";

  // Continuity: the first estimate of the new term IS the old filter's last
  // snapshot (drift values equal; propagation changes only the covariance),
  // not a reset (drift 0, covariance 0 with initial_variance 0).
  double to_snapshot = INFINITY;
  for (const auto& s : snapshots_->samples())
    if (s.msg.leader_term() == term) to_snapshot = std::min(to_snapshot, difference(*resumed, s.msg));
  const auto [dx, dp] = difference(before, *resumed);
  std::printf("  first new-term drift vs old leader's snapshot %.2e m; vs its last estimate %.4f m (estimate %.3f m), "
              "covariance diagonal change %.2e m^2\n",
              to_snapshot, dx, max_abs_drift(before), dp);
  EXPECT_LT(to_snapshot, 1e-9) << "the new leader did not resume from the old leader's snapshot";
  EXPECT_GT(max_abs_drift(*resumed), 0.5 * max_abs_drift(before)) << "drift reset at failover";
  EXPECT_LT(dx, 0.2) << "the new leader's drift does not continue the old estimate";
  for (const auto& d : resumed->drifts()) EXPECT_GT(d.covariance()[0], 1e-6) << "covariance reset";

  // And it fuses again: its snapshots count more updates than the old filter had.
  const uint64_t old_updates = snap->counters()[0];
  ASSERT_TRUE(wait_until(
      [&] {
        const auto v = snapshots_->samples();
        return !v.empty() && v.back().msg.leader_term() > term && v.back().msg.counters()[0] > old_updates + 5;
      },
      10s))
      << "the new leader does not fuse detections on top of the imported filter";
  const auto c = check_estimate(*last_drift(), world_->flight());
  EXPECT_LT(c.max_rel_error, 0.3);
}

TEST_F(Failover, KilledAndRestartedFollowerRejoinsWithoutResettingTheOthers) {
  start_swarm(4, swarm_config());
  const auto first = wait_leader(4, 20s);
  ASSERT_TRUE(first);
  const uint32_t L = first->leader_id();
  const uint64_t term = first->term();
  const uint32_t F = L == 4 ? 3 : 4;
  start_world();
  ASSERT_TRUE(wait_until(
      [&] {
        const auto d = last_drift();
        return d && d->drifts().size() == 4 && max_abs_drift(*d) > 0.1 &&
               status_->get(F, "localization_corrector", "drifts_accepted") > 10;
      },
      20s))
      << "the filter did not get going";

  const DriftEstimate before = *last_drift();
  kill9(F);
  world_->set_alive(F, false);
  ASSERT_TRUE(wait_leader(3, 10s)) << "the leader did not notice the follower's death";
  restart(F);
  world_->set_alive(F, true);
  ASSERT_TRUE(wait_leader(4, 15s)) << "the follower did not rejoin";
  ASSERT_TRUE(wait_until([&] { return status_->get(F, "localization_corrector", "drifts_accepted") > 10; }, 10s))
      << "the restarted follower receives no drift";
  world_->stop();

  for (const auto& s : leader_->samples()) {
    EXPECT_EQ(s.msg.leader_id(), L);
    EXPECT_EQ(s.msg.term(), term) << "a rejoining follower must not change the term";
  }
  // Nothing was reset: one term, the leader's update count never went back,
  // it never imported a snapshot (it was never re-activated), and the others'
  // estimates moved by updates only (a reset would jump by the whole drift).
  const auto v = drift_->samples();
  double worst = 0.0;
  for (size_t k = 1; k < v.size(); ++k) {
    EXPECT_EQ(v[k].msg.leader_term(), term);
    worst = std::max(worst, difference(v[k - 1].msg, v[k].msg).first);
  }
  uint64_t last = 0;
  for (const auto& s : snapshots_->samples()) {
    EXPECT_GE(s.msg.counters()[0], last) << "the leader's update count went back";
    last = s.msg.counters()[0];
  }
  EXPECT_EQ(status_->get(L, "drift_estimator", "snapshots_imported"), 0u);
  DriftEstimate others_before = before, others_after = v.back().msg;
  auto without_F = [&](DriftEstimate& m) {
    auto& d = m.drifts();
    d.erase(std::remove_if(d.begin(), d.end(), [&](const auto& x) { return x.drone_id() == F; }), d.end());
  };
  without_F(others_before);
  without_F(others_after);
  const double moved = difference(others_before, others_after).first;
  std::printf("follower %u killed and restarted: %zu drift estimates, largest step %.4f m, others moved %.3f m "
              "(estimates up to %.3f m)\n",
              F, v.size(), worst, moved, max_abs_drift(v.back().msg));
  EXPECT_GT(max_abs_drift(others_after), 0.5 * max_abs_drift(others_before)) << "the others' drift was reset";
  EXPECT_GT(max_abs_drift(others_before), 0.05);
}

}  // namespace
}  // namespace swarmsight::testing::net
