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
//    them). The leader sends every update (drift_tolerance_m: 0; the default
//    send policy holds back sub-centimetre changes on purpose). One frame at
//    a time, the next after all 4 saw the result or after 500 ms (counted
//    as no_update: a detection the filter's chi^2 gate rejects changes no
//    drift, about 0.1% of detections by design -- the leader's log names
//    every such drop).
//    In the same run, after the swarm is stopped, the floor: the same frames
//    through raw Fast DDS (benchmark writer -> swarmsight_dds_relay "relay"
//    process -> 8 readers: its own, 3 "reader" processes', 4 here), same
//    participant settings, types and QoS presets, same number of processes,
//    no components (dds_relay.cpp). Counters raw_* and p50/p99_over_raw.
//  BM_StartToElectedLeader: from spawning 4 containers to the first
//    /swarm/leader announcement received.
//
// Run: build/bin/swarmsight_bench --benchmark_filter='Detection|Leader'
// (build targets swarmsight_bench and swarmsight_dds_relay)
#include <benchmark/benchmark.h>
#include <unistd.h>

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
  explicit Swarm(const std::string& tag, const std::string& estimator_extra = "") {
    testing::unique_domain();
    dir = testing::temp_dir(tag);
    std::ofstream(dir + "/drone.yaml") << swarm_config(0.0, 1, "", "", estimator_extra);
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
  DriftReader(const std::string& name, Waker& waker, const std::string& topic = runtime::topics::kDrift)
      : tp(name), rec(tp, topic, runtime::QosPreset::kReliableState) {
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

constexpr const char* kRawIn = "/bench/raw_detections";  // dds_relay.cpp's topics
constexpr const char* kRawOut = "/bench/raw_drift";

struct Latencies {
  std::vector<double> all, first;  ///< [ms] per frame: the slowest / the fastest reader
  int missed = 0;                  ///< frames whose result no reader (or not all) saw within 500 ms
};

/// One frame at a time: publish, wait (without spinning) until every reader
/// has seen a changed drift after the publish, or 500 ms.
template <class Next, class Publish>
Latencies measure(int frames, Next next_frame, Publish publish, std::vector<std::unique_ptr<DriftReader>>& readers,
                  Waker& waker) {
  Latencies out;
  for (int i = 0; i < frames; ++i) {
    auto f = next_frame();
    if (!f) continue;
    const auto t0 = Clock::now();
    publish(*f);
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
      ++out.missed;
      continue;
    }
    out.all.push_back(*std::max_element(per.begin(), per.end()));
    out.first.push_back(*std::min_element(per.begin(), per.end()));
    // Space frames so each result is seen alone (and the filter is not saturated).
    std::this_thread::sleep_for(20ms);
  }
  return out;
}

void BM_DetectionToDriftEveryDrone(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  // drift_tolerance_m 0: every update is sent at once, as before the send
  // policy. With the default (1 cm) an update that moves no drone by more
  // than 1 cm is deliberately not sent until the 1 s refresh or the next
  // news (docs/algorithms_drift_filter.md): that is a bandwidth choice, not
  // path latency, and it would make this benchmark time the refresh.
  Swarm swarm("bench_latency", ", drift_tolerance_m: 0");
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

  uint32_t obs = 1;
  auto next_frame = [&]() {
    auto f = world.make_frame(obs, wall_now() - 0.1);
    obs = obs % 4 + 1;
    return f;
  };
  Latencies comp;
  for (auto _ : state)
    comp = measure(frames, next_frame, [&](const DetectionArray& f) { world.publish_frame(f); }, readers, waker);
  world.stop();
  state.counters["p50_ms"] = percentile(comp.all, 0.5);
  state.counters["p90_ms"] = percentile(comp.all, 0.90);
  state.counters["p99_ms"] = percentile(comp.all, 0.99);
  state.counters["max_ms"] = percentile(comp.all, 1.0);
  state.counters["first_reader_p50_ms"] = percentile(comp.first, 0.5);
  state.counters["frames"] = static_cast<double>(comp.all.size());
  state.counters["no_update"] = comp.missed;

  // ---- the floor, same run: raw Fast DDS writer -> relay -> readers -------
  // The same number of processes (this one + 4: one relay in the leader's
  // place, 3 plain readers in the followers'), the same participant settings,
  // types and QoS presets, 8 readers of the relayed topic (one per process of
  // the 4, and 4 here), the same frames; no components, no executor, no
  // filter: the relay writes from Fast DDS's listener thread (dds_relay.cpp).
  swarm.group.stop_all(3s);
  readers.clear();
  Waker raw_waker;
  std::vector<std::unique_ptr<DriftReader>> raw_readers;
  for (int k = 0; k < 4; ++k)
    raw_readers.push_back(std::make_unique<DriftReader>("raw_reader_" + std::to_string(k), raw_waker, kRawOut));
  runtime::ProcessGroup raw;
  const std::string relay_bin = testing::binary_dir() + "/bin/swarmsight_dds_relay";
  if (access(relay_bin.c_str(), X_OK) != 0) {
    state.SkipWithError("build target swarmsight_dds_relay (the raw baseline's processes)");
    return;
  }
  raw.spawn("raw_relay", {relay_bin, "relay", "--drones", "4"}, {}, swarm.dir + "/raw_relay.log");
  for (int k = 1; k < 4; ++k)
    raw.spawn("raw_reader_" + std::to_string(k), {relay_bin, "reader"}, {},
              swarm.dir + "/raw_reader_" + std::to_string(k) + ".log");
  eprosima::fastdds::dds::TypeSupport det_type(new msgs::Traits<DetectionArray>::PubSubType());
  auto* raw_topic = world_tp.topics().get(runtime::dds_topic_name(kRawIn), det_type);
  auto* raw_writer = world_tp.publisher()->create_datawriter(raw_topic, runtime::writer_qos(runtime::QosPreset::kEvent));
  auto raw_publish = [&](const DetectionArray& f) { raw_writer->write(const_cast<DetectionArray*>(&f)); };
  // Ready: a warm-up frame reaches all 4 readers (relay and readers matched).
  const bool raw_ready = testing::wait_until(
      [&] {
        if (auto f = next_frame()) measure(1, [&] { return f; }, raw_publish, raw_readers, raw_waker);
        for (auto& r : raw_readers) {
          std::lock_guard<std::mutex> l(r->mu);
          if (r->changes.empty()) return false;
        }
        return true;
      },
      20s, 100ms);
  if (!raw_ready) {
    state.SkipWithError("raw relay baseline never reached all 4 readers (see raw_*.log)");
    return;
  }
  const Latencies floor = measure(frames, next_frame, raw_publish, raw_readers, raw_waker);
  world_tp.publisher()->delete_datawriter(raw_writer);
  raw.stop_all(3s);
  state.counters["raw_p50_ms"] = percentile(floor.all, 0.5);
  state.counters["raw_p99_ms"] = percentile(floor.all, 0.99);
  state.counters["raw_max_ms"] = percentile(floor.all, 1.0);
  state.counters["raw_frames"] = static_cast<double>(floor.all.size());
  state.counters["raw_missed"] = floor.missed;
  state.counters["p50_over_raw"] = percentile(comp.all, 0.5) / percentile(floor.all, 0.5);
  state.counters["p99_over_raw"] = percentile(comp.all, 0.99) / percentile(floor.all, 0.99);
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
