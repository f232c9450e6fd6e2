// Container start-up: from spawning `swarmsight container` (state_publisher +
// swarm_monitor, the heartbeat config) to its first state received by another
// participant; resident memory once running; time to stop on SIGTERM.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <benchmark/benchmark.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "swarmsight/runtime/component.hpp"
#include "swarmsight/runtime/dds.hpp"
#include "swarmsight/runtime/participant.hpp"
#include "swarmsight/runtime/process_group.hpp"

namespace {

namespace dds = eprosima::fastdds::dds;
using namespace swarmsight;

class FirstState : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* r) override {
    swarmsight_msgs::msg::DroneState s;
    dds::SampleInfo si;
    while (r->take_next_sample(&s, &si) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (si.valid_data) last_id = static_cast<int>(s.drone_id());
  }
  std::atomic<int> last_id{-1};
};

void BM_ContainerStartup(benchmark::State& state) {
  const int domain = 20 + static_cast<int>(getpid() % 200);
  setenv("SWARMSIGHT_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  runtime::DdsConfig cfg;
  auto* p = runtime::create_participant(cfg, "bench_probe", {9998, false, "tool"});
  auto* sub = p->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  runtime::TopicCache topics(p);
  dds::TypeSupport type(new swarmsight_msgs::msg::DroneStatePubSubType());
  FirstState listener;
  auto* reader = sub->create_datareader(topics.get("rt/swarm/states", type),
                                        runtime::reader_qos(runtime::QosPreset::kState), &listener);
  const std::string exe = std::string(SWARMSIGHT_BINARY_DIR) + "/bin/swarmsight";
  const std::string config = std::string(SWARMSIGHT_SOURCE_DIR) + "/config/containers/heartbeat.yaml";
  double rss = 0, anon = 0, stop_ms = 0;
  int id = 100;
  for (auto _ : state) {
    ++id;
    listener.last_id = -1;
    runtime::ProcessGroup g;
    const auto t0 = std::chrono::steady_clock::now();
    g.spawn("c", {exe, "container", "--drone-id", std::to_string(id), "--config", config}, {}, "/dev/null");
    while (listener.last_id.load() != id) std::this_thread::yield();
    const auto t1 = std::chrono::steady_clock::now();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    state.PauseTiming();
    // Let it settle (discovery done, buffers allocated) before reading its memory.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    rss = runtime::resident_mib(g.children()[0].pid);
    anon = runtime::resident_mib(g.children()[0].pid, "RssAnon:");
    const auto s0 = std::chrono::steady_clock::now();
    g.signal(0, SIGTERM);
    g.wait_all(std::chrono::seconds(5));
    stop_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s0).count();
    state.ResumeTiming();
  }
  state.counters["rss_MiB"] = rss;
  state.counters["anon_MiB"] = anon;  // without the shared libraries' (clean, shared) file pages
  state.counters["stop_ms"] = stop_ms;
  reader->set_listener(nullptr);
  sub->delete_datareader(reader);
  p->delete_subscriber(sub);
  dds::DomainParticipantFactory::get_instance()->delete_participant(p);
  runtime::clean_stale_shm();
}
BENCHMARK(BM_ContainerStartup)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
