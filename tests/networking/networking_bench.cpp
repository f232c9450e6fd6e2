// Swarm networking benchmarks on loopback with 4 real drone containers
// (leader_election + drift_estimator + localization_corrector each):
//
//  BM_DetectionToDriftEveryDrone: from a detection frame published (the
//    world's participant, states flowing at 20 Hz) to the resulting drift
//    estimate received by every one of 4 drone readers. The readers are 4
//    participants of the benchmark process, one per drone, with the QoS of
//    the drones' localization_corrector reader (the containers' own readers
//    receive the same samples but cannot be timed from outside). "Resulting":
//    the first estimate whose drift values differ from the reader's previous
//    one (drift values change only on an update; periodic estimates repeat
//    them). One frame at a time, the next after all 4 saw the result or
//    after 500 ms (counted as no_update: a detection the filter's chi^2 gate
//    rejects changes no drift, about 0.1% of detections by design -- the
//    leader's log names every such drop).
//  BM_StartToElectedLeader: from spawning 4 containers to the first
//    /swarm/leader announcement received.
//
// Run: build/bin/swarmsight_bench --benchmark_filter='Detection|Leader'
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <fstream>
#include <numeric>

#include "swarm_harness.hpp"

namespace {

using namespace swarmsight;
using namespace swarmsight::testing::net;
using namespace std::chrono_literals;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5));
  return v[k];
}

struct Swarm {
  std::string dir;
  runtime::ProcessGroup group;
  explicit Swarm(const std::string& tag) {
    testing::unique_domain();
    dir = testing::temp_dir(tag);
    std::ofstream(dir + "/drone.yaml") << swarm_config();
  }
  ~Swarm() {
    group.stop_all(3s);
    runtime::clean_stale_shm();
  }
  void start(uint32_t n) {
    for (uint32_t id = 1; id <= n; ++id)
      group.spawn("drone_" + std::to_string(id),
                  {testing::swarmsight_binary(), "container", "--drone-id", std::to_string(id), "--config",
                   dir + "/drone.yaml"},
                  {}, dir + "/drone_" + std::to_string(id) + ".log");
  }
};

/// Wakes the benchmark thread when any reader sees a change: the benchmark
/// must not spin (a spinning waiter takes one of the 2 cores from the
/// containers it measures).
struct Waker {
  std::mutex mu;
  std::condition_variable cv;
  void notify() {
    { std::lock_guard<std::mutex> l(mu); }
    cv.notify_all();
  }
};

/// A drone's drift reader: arrival times of estimates with new drift values.
struct DriftReader {
  testing::TestParticipant tp;
  Recorder<DriftEstimate> rec;
  std::mutex mu;
  std::vector<Clock::time_point> changes;
  std::vector<double> last;
  DriftReader(const std::string& name, Waker& waker)
      : tp(name), rec(tp, runtime::topics::kDrift, runtime::QosPreset::kReliableState) {
    rec.keep(false);
    rec.on_sample([this, &waker](Clock::time_point t, const DriftEstimate& m) {
      std::vector<double> x;
      for (const auto& d : m.drifts()) x.insert(x.end(), {d.drift().x(), d.drift().y(), d.drift().z()});
      bool changed = false;
      {
        std::lock_guard<std::mutex> l(mu);
        changed = x != last && !last.empty();
        if (changed) changes.push_back(t);
        last = std::move(x);
      }
      if (changed) waker.notify();
    });
  }
  std::optional<Clock::time_point> first_change_after(Clock::time_point t) {
    std::lock_guard<std::mutex> l(mu);
    auto it = std::lower_bound(changes.begin(), changes.end(), t);
    if (it == changes.end()) return std::nullopt;
    return *it;
  }
};

void BM_DetectionToDriftEveryDrone(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  Swarm swarm("bench_latency");
  testing::TestParticipant observer("observer");
  Recorder<LeaderState> leader(observer, runtime::topics::kLeader, runtime::QosPreset::kReliableState);
  Waker waker;
  std::vector<std::unique_ptr<DriftReader>> readers;
  for (int k = 0; k < 4; ++k)
    readers.push_back(std::make_unique<DriftReader>("drone_reader_" + std::to_string(k), waker));
  swarm.start(4);
  if (!testing::wait_until(
          [&] {
            const auto v = leader.samples();
            return !v.empty() && v.back().msg.members().size() == 4;
          },
          30s)) {
    state.SkipWithError("no leader");
    return;
  }
  testing::TestParticipant world_tp("world");
  World world(world_tp, {1, 2, 3, 4}, 5);
  world.auto_frames = false;
  world.start();
  // Ready: every reader has an estimate of all 4 drones.
  if (!testing::wait_until(
          [&] {
            for (auto& r : readers) {
              std::lock_guard<std::mutex> l(r->mu);
              if (r->last.size() != 12) return false;
            }
            return true;
          },
          15s)) {
    state.SkipWithError("no drift estimate of 4 drones");
    return;
  }
  // The first frame's image time (now - 0.1 s) must lie inside every drone's
  // pose history, or the leader rightly drops it as too old: 0.4 s more of
  // states after the leader had its first ones.
  const uint64_t sent_at_ready = world.states_sent();
  if (!testing::wait_until([&] { return world.states_sent() >= sent_at_ready + 4 * 8; }, 5s)) {
    state.SkipWithError("world states not flowing");
    return;
  }

  std::vector<double> lat_all, lat_first;
  int missed = 0;
  uint32_t obs = 1;
  for (auto _ : state) {
    for (int i = 0; i < frames; ++i) {
      auto f = world.make_frame(obs, wall_now() - 0.1);
      obs = obs % 4 + 1;
      if (!f) continue;
      const auto t0 = Clock::now();
      world.publish_frame(*f);
      std::vector<double> per(readers.size(), NAN);
      std::unique_lock<std::mutex> wl(waker.mu);
      const bool ok = waker.cv.wait_until(wl, t0 + 500ms, [&] {
            bool all = true;
            for (size_t r = 0; r < readers.size(); ++r) {
              if (!std::isnan(per[r])) continue;
              if (auto t = readers[r]->first_change_after(t0))
                per[r] = std::chrono::duration<double, std::milli>(*t - t0).count();
              else
                all = false;
            }
            return all;
          });
      wl.unlock();
      if (!ok) {
        ++missed;
        continue;
      }
      lat_all.push_back(*std::max_element(per.begin(), per.end()));
      lat_first.push_back(*std::min_element(per.begin(), per.end()));
      // Space frames so each result is seen alone (and the filter is not saturated).
      std::this_thread::sleep_for(20ms);
    }
  }
  world.stop();
  state.counters["p50_ms"] = percentile(lat_all, 0.5);
  state.counters["p90_ms"] = percentile(lat_all, 0.90);
  state.counters["p99_ms"] = percentile(lat_all, 0.99);
  state.counters["max_ms"] = percentile(lat_all, 1.0);
  state.counters["first_reader_p50_ms"] = percentile(lat_first, 0.5);
  state.counters["frames"] = static_cast<double>(lat_all.size());
  state.counters["no_update"] = missed;
}
BENCHMARK(BM_DetectionToDriftEveryDrone)->Arg(300)->Iterations(1)->Unit(benchmark::kSecond);

/// Seconds of the day of a container log line "[HH:MM:SS.mmm] ..." containing `what` (NAN if none).
double log_time_of(const std::string& log, const std::string& what) {
  const auto at = log.find(what);
  if (at == std::string::npos) return NAN;
  const auto line = log.rfind('\n', at);
  const size_t b = line == std::string::npos ? 0 : line + 1;
  int h = 0, m = 0;
  double s = 0;
  if (std::sscanf(log.c_str() + b, "[%d:%d:%lf]", &h, &m, &s) != 3) return NAN;
  return h * 3600.0 + m * 60.0 + s;
}

double local_seconds_of_day() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t tt = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  localtime_r(&tt, &tm);
  const double frac = std::chrono::duration<double>(now.time_since_epoch()).count() - static_cast<double>(tt);
  return tm.tm_hour * 3600.0 + tm.tm_min * 60.0 + tm.tm_sec + frac;
}

void BM_StartToElectedLeader(benchmark::State& state) {
  std::vector<double> t, loaded, decided;
  for (auto _ : state) {
    Swarm swarm("bench_election");
    testing::TestParticipant observer("observer");
    Recorder<LeaderState> leader(observer, runtime::topics::kLeader, runtime::QosPreset::kReliableState);
    const auto t0 = Clock::now();
    const double day0 = local_seconds_of_day();
    swarm.start(4);
    if (!testing::wait_until([&] { return leader.count() > 0; }, 30s)) {
      state.SkipWithError("no leader");
      return;
    }
    t.push_back(std::chrono::duration<double>(leader.samples().front().received - t0).count());
    // Breakdown from the leader's log: its components loaded, its decision.
    const uint32_t L = leader.samples().front().msg.leader_id();
    const std::string log = testing::read_file(swarm.dir + "/drone_" + std::to_string(L) + ".log");
    loaded.push_back(log_time_of(log, "loaded component 'localization_corrector'") - day0);
    decided.push_back(log_time_of(log, "became leader") - day0);
  }
  auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); };
  state.counters["mean_s"] = mean(t);
  state.counters["max_s"] = *std::max_element(t.begin(), t.end());
  state.counters["leader_loaded_s"] = mean(loaded);
  state.counters["leader_decided_s"] = mean(decided);
}
BENCHMARK(BM_StartToElectedLeader)->Iterations(5)->Unit(benchmark::kSecond);

}  // namespace
