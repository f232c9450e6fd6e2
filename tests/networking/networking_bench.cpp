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
//    a time (1000 frames, so that the p99 is the 10th worst, not the 3rd),
//    the next after all 4 saw the result or after 500 ms (counted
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
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <numeric>
#include <sstream>

#include <benchmark/benchmark.h>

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
    std::string extra = estimator_extra;  // "{dir}": this swarm's directory
    for (auto p = extra.find("{dir}"); p != std::string::npos; p = extra.find("{dir}")) extra.replace(p, 5, dir);
    std::ofstream(dir + "/drone.yaml") << swarm_config(0.0, 1, "", "", extra);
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
  struct Change {
    Clock::time_point t;      ///< arrival (steady clock)
    double source_s = 0.0;    ///< the writer's source timestamp (system time)
    double received_s = 0.0;  ///< arrival (system time)
    bool operator<(const Clock::time_point& x) const { return t < x; }
  };
  testing::TestParticipant tp;
  Recorder<DriftEstimate> rec;
  std::mutex mu;
  std::vector<Change> changes;
  std::vector<double> last;
  DriftReader(const std::string& name, Waker& waker, const std::string& topic = runtime::topics::kDrift)
      : tp(name), rec(tp, topic, runtime::QosPreset::kReliableState) {
    rec.keep(false);
    rec.on_sample_timed([this, &waker](Clock::time_point t, double src, double rx, const DriftEstimate& m) {
      std::vector<double> x;
      for (const auto& d : m.drifts()) x.insert(x.end(), {d.drift().x(), d.drift().y(), d.drift().z()});
      bool changed = false;
      {
        std::lock_guard<std::mutex> l(mu);
        changed = x != last && !last.empty();
        if (changed) changes.push_back({t, src, rx});
        last = std::move(x);
      }
      if (changed) waker.notify();
    });
  }
  std::optional<Change> first_change_after(Clock::time_point t) {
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
  /// Per frame in `all`: the system time of the publish [s], and the slowest
  /// reader's sample: its writer's source timestamp and its arrival [s].
  std::vector<double> sent_s, result_source_s, result_received_s;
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
    const double t0_s = wall_now();
    publish(*f);
    std::vector<double> per(readers.size(), NAN);
    std::vector<DriftReader::Change> got(readers.size());
    std::unique_lock<std::mutex> wl(waker.mu);
    const bool ok = waker.cv.wait_until(wl, t0 + 500ms, [&] {
      bool all = true;
      for (size_t r = 0; r < readers.size(); ++r) {
        if (!std::isnan(per[r])) continue;
        if (auto c = readers[r]->first_change_after(t0)) {
          per[r] = std::chrono::duration<double, std::milli>(c->t - t0).count();
          got[r] = *c;
        } else {
          all = false;
        }
      }
      return all;
    });
    wl.unlock();
    if (!ok) {
      ++out.missed;
      continue;
    }
    const auto slowest = std::max_element(per.begin(), per.end());
    out.all.push_back(*slowest);
    out.first.push_back(*std::min_element(per.begin(), per.end()));
    const auto& c = got[static_cast<size_t>(slowest - per.begin())];
    out.sent_s.push_back(t0_s);
    out.result_source_s.push_back(c.source_s);
    out.result_received_s.push_back(c.received_s);
    // Space frames so each result is seen alone (and the filter is not saturated).
    std::this_thread::sleep_for(20ms);
  }
  return out;
}

/// The leader's trace lines (drift_estimator latency_trace): detection source,
/// Fast DDS reception and executor take times [s] of each traced frame.
struct LeaderTimes {
  double source_s, received_s, taken_s;
};
std::vector<LeaderTimes> read_leader_traces(const std::string& dir) {
  std::vector<LeaderTimes> out;
  for (uint32_t id = 1; id <= 4; ++id) {
    std::ifstream in(dir + "/leader_" + std::to_string(id) + ".csv");
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      double v[7];
      int k = 0;
      std::stringstream ss(line);
      std::string cell;
      while (k < 7 && std::getline(ss, cell, ',')) v[k++] = std::atof(cell.c_str());
      if (k == 7 && v[5] > 0.0 && v[6] > 0.0) out.push_back({v[3], v[5], v[6]});
    }
  }
  return out;
}

/// Where the time goes (issue 18 item 5), per frame, on one system clock:
///   components: detection write -> leader's Fast DDS reception (hop 1)
///               -> its executor takes it (hand-off) -> the estimate's write
///               starts (filter update, policy) -> the slowest reader has it
///               (the reliable write to 8 readers and hop 2);
///   raw:        detection write -> the relay's write starts (hop 1 and the
///               relay) -> the slowest reader has it.
/// p50/p99 of each segment, and each segment's mean over the frames whose
/// total is at or above the p99 (what the tail is made of).
void split_counters(benchmark::State& state, const Latencies& comp, const Latencies& raw, const std::string& dir) {
  const auto leader = read_leader_traces(dir);
  std::vector<double> hop1, handoff, compute, send, total;
  for (size_t k = 0; k < comp.all.size(); ++k) {
    const LeaderTimes* m = nullptr;
    for (const auto& l : leader)
      if (std::abs(l.source_s - comp.sent_s[k]) < 0.002) m = &l;
    if (!m) continue;
    hop1.push_back(1e3 * (m->received_s - m->source_s));
    handoff.push_back(1e3 * (m->taken_s - m->received_s));
    compute.push_back(1e3 * (comp.result_source_s[k] - m->taken_s));
    send.push_back(1e3 * (comp.result_received_s[k] - comp.result_source_s[k]));
    total.push_back(comp.all[k]);
  }
  state.counters["split_frames"] = static_cast<double>(total.size());
  auto put = [&](const std::string& name, const std::vector<double>& v, const std::vector<double>& tot) {
    state.counters[name + "_p50_ms"] = percentile(v, 0.5);
    state.counters[name + "_p99_ms"] = percentile(v, 0.99);
    const double cut = percentile(tot, 0.99);
    double sum = 0.0;
    int n = 0;
    for (size_t k = 0; k < v.size(); ++k)
      if (tot[k] >= cut) {
        sum += v[k];
        ++n;
      }
    state.counters[name + "_in_tail_ms"] = n ? sum / n : NAN;
  };
  put("c_hop1", hop1, total);
  put("c_handoff", handoff, total);
  put("c_compute", compute, total);
  put("c_send", send, total);
  std::vector<double> r_relay, r_send;
  for (size_t k = 0; k < raw.all.size(); ++k) {
    r_relay.push_back(1e3 * (raw.result_source_s[k] - raw.sent_s[k]));
    r_send.push_back(1e3 * (raw.result_received_s[k] - raw.result_source_s[k]));
  }
  put("r_hop1_relay", r_relay, raw.all);
  put("r_send", r_send, raw.all);
}

void BM_DetectionToDriftEveryDrone(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  // drift_tolerance_m 0: every update is sent at once, as before the send
  // policy. With the default (1 cm) an update that moves no drone by more
  // than 1 cm is deliberately not sent until the 1 s refresh or the next
  // news (docs/algorithms_drift_filter.md): that is a bandwidth choice, not
  // path latency, and it would make this benchmark time the refresh.
  // latency_trace: the leader's times of each frame (Fast DDS reception,
  // executor take) and of the estimate it caused, for the split below.
  // Experiment (docs/benchmarks.md): SWARMSIGHT_BENCH_DRIFT_TOLERANCE_M=0.000001
  // sends every update at once but, unlike 0, no full re-send at each 10 Hz tick.
  const char* tol_env = std::getenv("SWARMSIGHT_BENCH_DRIFT_TOLERANCE_M");
  const std::string tolerance = tol_env ? tol_env : "0";
  state.counters["drift_tolerance_m"] = std::atof(tolerance.c_str());
  // A/B of the detection cut: SWARMSIGHT_BENCH_STANDBY_DETECTIONS=1 gives
  // every drone a detection reader, as before it (4 readers per frame, not 1).
  const bool standby = std::getenv("SWARMSIGHT_BENCH_STANDBY_DETECTIONS") != nullptr;
  state.counters["standby_detections"] = standby ? 1.0 : 0.0;
  Swarm swarm("bench_latency", ", drift_tolerance_m: " + tolerance + ", latency_trace: \"{dir}/leader_{id}.csv\"" +
                                   (standby ? ", standby_detections: true" : ""));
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
  // Diagnostic (not the reported floor): SWARMSIGHT_BENCH_RAW_UNDER_LOAD=1
  // keeps the containers and the world's 20 Hz states running through the raw
  // part, to see how much of the components' tail is that background.
  const bool raw_under_load = std::getenv("SWARMSIGHT_BENCH_RAW_UNDER_LOAD") != nullptr;
  if (!raw_under_load) world.stop();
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
  if (!raw_under_load) swarm.group.stop_all(3s);
  readers.clear();
  state.counters["raw_under_load"] = raw_under_load;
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
  if (raw_under_load) world.stop();
  state.counters["raw_p50_ms"] = percentile(floor.all, 0.5);
  state.counters["raw_p99_ms"] = percentile(floor.all, 0.99);
  state.counters["raw_max_ms"] = percentile(floor.all, 1.0);
  state.counters["raw_frames"] = static_cast<double>(floor.all.size());
  state.counters["raw_missed"] = floor.missed;
  state.counters["p50_over_raw"] = percentile(comp.all, 0.5) / percentile(floor.all, 0.5);
  state.counters["p99_over_raw"] = percentile(comp.all, 0.99) / percentile(floor.all, 0.99);
  split_counters(state, comp, floor, swarm.dir);
}
BENCHMARK(BM_DetectionToDriftEveryDrone)->Arg(1000)->Iterations(1)->Unit(benchmark::kSecond);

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
