// A hostile peer against a launched swarm (issue 17 item 3,
// docs/reliability.md "Hostile peer"): `swarmsight launch` of test_line4_short
// in active mode at 1x (sim container + 4 drone containers, real Fast DDS on
// loopback) while a participant of this test process (HostilePeer) publishes
// garbage on every topic the containers read: NaN and ±inf fields, zero and
// huge sizes (images claiming 100 MB, point clouds whose fields disagree with
// their data, 3000 detections), unknown and "negative" drone ids, stamps far
// in the future and past, duplicates, filter snapshots of the wrong
// dimension, leader terms of 2^63 and 2^64 - 1, 300 invented drones and a
// flood of states at 10 kHz. The containers keep running, every drop is
// counted by reason on /swarm/status, memory stays bounded, the leader's
// drift estimate never holds a NaN and the honest drones' drift converges.
#include "hostile_peer.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "swarm_watch.hpp"
#include "test_support.hpp"

namespace swarmsight::testing {
namespace {

using namespace std::chrono_literals;
using swarmsight_msgs::msg::DriftEstimate;

constexpr double kAttackS = 40.0;      // [s] wall
constexpr uint32_t kInsiderId = 5;     // not one of the swarm's 0..3
constexpr double kRssBoundMib = 64.0;  // [MiB] growth of any container over its RSS before the attack
constexpr double kRpeMeanBoundM = 3.5;  // [m] RPE(paper) mean of the flight: 1.5 x the clean runs' largest (2.33)

bool honest(const DriftEstimate& m) { return m.header().frame_id() != "hostile"; }

bool finite(const DriftEstimate& m) {
  for (const auto& d : m.drifts()) {
    if (!std::isfinite(d.drift().x()) || !std::isfinite(d.drift().y()) || !std::isfinite(d.drift().z())) return false;
    for (double c : d.covariance())
      if (!std::isfinite(c)) return false;
  }
  return true;
}

/// Finite is not enough: a drift of 10^260 m (seen once, 2026-12-25: the
/// leader's last estimate for two honest drones) is a corrupted filter too.
/// No VIO drifts 10^5 m (the bound every input is held to).
bool plausible(const DriftEstimate& m) {
  for (const auto& d : m.drifts())
    if (std::abs(d.drift().x()) > 1e5 || std::abs(d.drift().y()) > 1e5 || std::abs(d.drift().z()) > 1e5) return false;
  return true;
}

TEST(HostilePeer, SwarmKeepsFlyingCountsEveryDropStaysBoundedAndTheFilterNeverHoldsNan) {
  const std::string dir = temp_dir("hostile_peer");
  const std::string out = dir + "/out";
  TestParticipant tp("hostile_watch");
  SwarmWatch watch(tp, out);
  Probe<DriftEstimate> drift(tp, topics::kDrift, runtime::QosPreset::kReliableState);
  HostilePeer peer(4, 17);                 // an outsider (role tool)
  HostilePeer insider(4, 18, kInsiderId);  // a drone with valid credentials gone rogue
  runtime::ProcessGroup group;
  // --fidelity ideal: a transport test; with the realistic default the forward
  // 5 m camera map rejects (nearly) every task and no detection happens
  // (docs/experiments.md, issue 14), which would leave nothing to measure here.
  const size_t l = group.spawn("launch",
                               {swarmsight_binary(), "launch", source_dir() + "/config/scenarios/test_line4_short.yaml",
                                "--mode", "active", "--seed", "1", "--speed", "1", "--duration", "75", "--out", out,
                                "--domain", std::to_string(unique_domain()), "--fidelity", "ideal"},
                               {}, dir + "/launch.log");
  auto running = [&] {
    group.poll();
    return group.children()[l].running;
  };
  // The swarm flies and its leader publishes drift estimates.
  ASSERT_TRUE(wait_until(
      [&] {
        if (!running()) return true;
        for (const auto& m : drift.samples())
          if (honest(m) && !m.drifts().empty()) return true;
        return false;
      },
      90s))
      << read_file(dir + "/launch.log");
  ASSERT_TRUE(running()) << read_file(dir + "/launch.log");
  watch.sample();
  // The leader's fused detections, before, at the end of and after the attack.
  auto updates = [&] {
    uint64_t best = 0;
    for (uint32_t id = 0; id < 4; ++id)
      best = std::max(best, watch.board().counter(id, "drift_estimator", "updates_applied").value_or(0));
    return best;
  };
  const uint64_t updates0 = updates();
  std::map<std::string, double> rss0;
  for (const auto& p : watch.processes()) rss0[p] = watch.of(p).back().rss_mib;

  // The attack: rounds of every kind of garbage, then the flood, then invented drones.
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  bool flooded = false, invented = false;
  int rounds = 0;
  double next_sample = 2.0;
  while (elapsed() < kAttackS && running()) {
    const double t = peer.clock();
    if (!flooded && elapsed() > 10.0) {
      peer.flood_states(t, 10000.0, 3.0);
      flooded = true;
    } else if (!invented && elapsed() > 20.0) {
      peer.invent_drones(t, 300);
      invented = true;
    } else {
      peer.round(t);
      insider.round(t);
      ++rounds;
    }
    if (elapsed() > next_sample) {
      watch.sample();
      next_sample += 2.0;
    }
    // Paces the rounds (~20 per second); no synchronisation depends on it.
    wait_until([] { return false; }, 50ms, 50ms);
  }
  const double attack_s = elapsed();
  const uint64_t updates1 = updates();
  // The flight goes on to its end.
  const bool ended = wait_until(
      [&] {
        if (elapsed() > next_sample) {
          watch.sample();
          next_sample += 2.0;
        }
        return !running();
      },
      150s, 100ms);
  const uint64_t updates2 = updates();
  const auto& c = group.children()[l];
  const int rc = ended ? (c.term_signal ? -c.term_signal : c.exit_code) : 999;
  group.stop_all(std::chrono::seconds(5));
  runtime::clean_stale_shm();
  watch.write(out, "hostile");
  const std::string log = read_file(dir + "/launch.log");

  uint64_t written = 0;
  for (const auto& [topic, n] : peer.written()) {
    const uint64_t both = n + (insider.written().count(topic) ? insider.written().at(topic) : 0);
    std::printf("hostile peers: %-32s %llu samples\n", topic.c_str(), static_cast<unsigned long long>(both));
    written += both;
  }
  std::printf("hostile peer: %d rounds, %llu samples written in %.1f s (DDS refused %llu)\n", rounds,
              static_cast<unsigned long long>(written), attack_s, static_cast<unsigned long long>(peer.refused()));

  // 1. Every container kept running and the flight ended normally.
  ASSERT_EQ(rc, 0) << log;
  const auto report = nlohmann::json::parse(read_file(out + "/report.json"));
  EXPECT_TRUE(report["failures"].empty()) << report["failures"].dump();

  // 2. Every attacked input counted its drops by reason on /swarm/status.
  const auto drops = watch.board().drops();
  std::map<std::string, uint64_t> by_reason;  // "component/drop.reason" summed over the drones
  for (const auto& [p, reasons] : drops)
    for (const auto& [k, v] : reasons) by_reason[k] += v;
  for (const auto& [k, v] : by_reason) std::printf("  %-52s %llu\n", k.c_str(), static_cast<unsigned long long>(v));
  const char* expected[] = {
      // The outsider: every sample claiming a drone, refused by the sender binding.
      "drift_estimator/drop.state_sender_mismatch",  // states in honest and invented drones' names, the flood
      "drift_estimator/drop.snapshot_sender_mismatch",
      "drift_estimator/drop.detection_sender_mismatch",  // detection frames in honest observers' names
      "leader_election/drop.leader_sender_mismatch",
      "localization_corrector/drop.drift_sender_mismatch",
      "observation_executor/drop.task_sender_mismatch",
      "yaw_planner/drop.status_sender_mismatch",
      // The insider (drone 5): refused on the values.
      "drift_estimator/drop.invalid_state",                         // NaN/inf states, zero quaternions
      "drift_estimator/drop.future_state",                          // stamps 10^6 s ahead
      "drift_estimator/drop.invalid_snapshot",                      // wrong dimension, NaN, duplicate ids
      "drift_estimator/drop.invalid",                               // NaN detections (3000 per frame)
      "drift_estimator/drop.future_detection",                      // image times 10^6 s ahead
      "leader_election/drop.term_jump",                             // LeaderState term 2^63 and 2^64 - 1
      "localization_corrector/drop.drift_not_from_elected_leader",  // drift of "leader 5"
      "observation_executor/drop.task_not_from_elected_leader",     // tasks of "leader 5"
      "localization_corrector/drop.future_odometry",                // VIO stamped 10^6 s ahead
      "yaw_planner/drop.bad_status",                                // status code 200, reason 250
      // Both, on the per-drone topics (no sender binding there).
      "localization_corrector/drop.nan_odometry",
      "state_publisher/drop.nan_odometry",
      "observation_executor/drop.bad_odometry",
      "observation_executor/drop.bad_path",  // NaN and non-increasing stamps
      "local_mapper/drop.nan_odometry",
  };
  for (const char* k : expected) EXPECT_GT(by_reason[k], 0u) << k << "\n" << watch.board().describe();
  // No forged task reached an executor's state machine: the insider's are
  // refused as not from the elected leader, the outsider's at the sender
  // binding, and the honest leader sends no task of NaN or of a wild term
  // (which the state machine would reject with reason NONE).
  for (uint32_t id = 0; id < 4; ++id)
    EXPECT_EQ(watch.board().counter(id, "observation_executor", "rejected.NONE").value_or(0), 0u) << "drone " << id;
  // The simulator (no /swarm/status) took no yaw command, odometry, task or status from the peer.
  EXPECT_GT(report["modes"]["active"]["world_sim"]["dropped_inputs"].get<int>(), 0);

  // 3. Memory bounded: no container grew by more than kRssBoundMib over the attack.
  for (const auto& p : watch.processes()) {
    double rss_max = 0;
    for (const auto& r : watch.of(p)) rss_max = std::max(rss_max, r.rss_mib);
    std::printf("%-8s RSS before the attack %.1f MiB, max %.1f MiB (+%.1f)\n", p.c_str(), rss0[p], rss_max,
                rss_max - rss0[p]);
    EXPECT_LE(rss_max - rss0[p], kRssBoundMib) << p;
  }

  // 4. The leader's drift estimate never held a NaN or an inf, and never an invented drone past the cap.
  size_t honest_n = 0, max_drones = 0, implausible = 0;
  uint64_t first_implausible = 0;
  for (const auto& m : drift.samples()) {
    if (!honest(m)) continue;
    ++honest_n;
    max_drones = std::max(max_drones, m.drifts().size());
    ASSERT_TRUE(finite(m)) << "drift estimate seq " << m.seq() << " of leader " << m.leader_id();
    if (!plausible(m) && implausible++ == 0) first_implausible = m.seq();
    ASSERT_LT(m.leader_term(), 1000u) << "a forged term reached the leader";
  }
  EXPECT_EQ(implausible, 0u) << "drift beyond 1e5 m, first in estimate seq " << first_implausible;
  EXPECT_GT(honest_n, 100u);
  EXPECT_LE(max_drones, 256u);
  std::printf("honest drift estimates: %zu, largest %zu drones\n", honest_n, max_drones);

  // 5. The honest drones' drift converges: the last estimate's variance of
  // every honest drone is small and the flight's relative error stays that of
  // a working filter.
  std::optional<DriftEstimate> last;  // a copy: samples() returns one
  for (const auto& m : drift.samples())
    if (honest(m)) last = m;
  ASSERT_TRUE(last.has_value());
  const auto& a = report["modes"]["active"];
  std::printf("leader's updates_applied: %llu before the attack, %llu at its end, %llu after the flight\n",
              static_cast<unsigned long long>(updates0), static_cast<unsigned long long>(updates1),
              static_cast<unsigned long long>(updates2));
  EXPECT_GT(updates1, updates0) << "the filter kept fusing during the attack";
  EXPECT_GT(updates2, updates1) << "and after it";
  double worst_sigma = 0;
  for (const auto& d : last->drifts()) {
    const double s = std::sqrt(std::max({d.covariance()[0], d.covariance()[4], d.covariance()[8]}));
    std::printf("  drone %u: drift (%.3f, %.3f, %.3f) m, largest sigma %.3f m\n", d.drone_id(), d.drift().x(),
                d.drift().y(), d.drift().z(), s);
    worst_sigma = std::max(worst_sigma, s);
  }
  // The honest drones and at most the insider (it announces a drone id of its own).
  std::set<uint32_t> in_filter;
  for (const auto& d : last->drifts()) in_filter.insert(d.drone_id());
  for (uint32_t id = 0; id < 4; ++id) EXPECT_TRUE(in_filter.count(id)) << id;
  EXPECT_LE(in_filter.size(), 5u);
  std::printf("active: RPE(paper) mean %.3f m, final %.3f m, detections used %d, tasks %s\n",
              a["rpe_paper_mean"].get<double>(), a["rpe_paper_final"].get<double>(), a["detections_used"].get<int>(),
              a["tasks"].dump().c_str());
  EXPECT_GT(a["detections_used"].get<int>(), 0);
  EXPECT_EQ(a["collisions"].get<int>(), 0);
  EXPECT_TRUE(std::isfinite(a["rpe_paper_final"].get<double>()));
  // 6. The corrected relative error stays that of an unattacked flight. Clean
  // runs of this launch (same command, no peers; docs/reliability.md): RPE(paper)
  // mean 2.04-2.15 m in three runs, 2.27-2.33 m in two earlier ones. The bound
  // is 1.5 x the largest (a loaded host and the attack's CPU cost the flight
  // some detections); under attack 2.51-2.83 m in three runs. What it catches
  // is the failure this test found: forged tasks and detections took the mean
  // to 4.8-13.8 m.
  EXPECT_LE(a["rpe_paper_mean"].get<double>(), kRpeMeanBoundM);
}

}  // namespace
}  // namespace swarmsight::testing
