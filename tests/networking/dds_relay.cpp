// The raw Fast DDS two-hop baseline of BM_DetectionToDriftEveryDrone
// (networking_bench.cpp, issue 18 item 5): a process with no components, no
// executor, no filter -- the floor that the component path is measured against.
//
//   swarmsight_dds_relay relay --drones 4   (the "leader": reads /bench/raw_detections,
//                                             writes one DriftEstimate per sample from
//                                             Fast DDS's listener thread, and reads it too)
//   swarmsight_dds_relay reader             (a "follower": only reads /bench/raw_drift)
//
// Same participant settings as a container (runtime::create_participant with
// the default DdsConfig: UDP on loopback, 0.1 s heartbeats), the same types and
// QoS presets as the real topics (/swarm/detections: event; /swarm/drift:
// reliable_state), one participant per process. The domain comes from
// SWARMSIGHT_DOMAIN_ID. Stops on SIGTERM/SIGINT.
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "swarmsight/runtime/component.hpp"
#include "swarmsight/runtime/dds.hpp"
#include "swarmsight/runtime/participant.hpp"
#include "swarmsight/runtime/process_group.hpp"

namespace {

namespace dds = eprosima::fastdds::dds;
using namespace swarmsight;
using eprosima::fastrtps::types::ReturnCode_t;

constexpr const char* kRawIn = "/bench/raw_detections";
constexpr const char* kRawOut = "/bench/raw_drift";

/// Takes every sample (like a component's drain); `on_sample` runs on Fast DDS's thread.
template <class Msg>
class Taker : public dds::DataReaderListener {
 public:
  std::function<void(const Msg&)> on_sample;
  std::atomic<uint64_t> count{0};
  void on_data_available(dds::DataReader* r) override {
    Msg m;
    dds::SampleInfo si;
    while (r->take_next_sample(&m, &si) == ReturnCode_t::RETCODE_OK)
      if (si.valid_data) {
        ++count;
        if (on_sample) on_sample(m);
      }
  }
};

int run(bool relay, uint32_t drones) {
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);
  runtime::stop_with_parent();

  runtime::DdsConfig cfg;  // a container's defaults; the domain from SWARMSIGHT_DOMAIN_ID
  auto* p = runtime::create_participant(cfg, relay ? "raw_relay" : "raw_reader", {0, false, "tool"});
  auto* pub = p->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  auto* sub = p->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  auto topics = std::make_unique<runtime::TopicCache>(p);
  const auto tuning = cfg.qos_tuning();
  dds::TypeSupport drift_type(new msgs::Traits<swarmsight_msgs::msg::DriftEstimate>::PubSubType());
  auto* out_topic = topics->get(runtime::dds_topic_name(kRawOut), drift_type);

  // Every process reads the relayed estimate (the containers' localization_corrector).
  Taker<swarmsight_msgs::msg::DriftEstimate> out_reader;
  auto* r_out = sub->create_datareader(out_topic, runtime::reader_qos(runtime::QosPreset::kReliableState, tuning),
                                       &out_reader, dds::StatusMask::data_available());

  Taker<swarmsight_msgs::msg::DetectionArray> in_reader;
  dds::DataReader* r_in = nullptr;
  dds::DataWriter* w_out = nullptr;
  uint64_t seq = 0;  // outlives the listener (removed before return)
  if (relay) {
    dds::TypeSupport det_type(new msgs::Traits<swarmsight_msgs::msg::DetectionArray>::PubSubType());
    auto* in_topic = topics->get(runtime::dds_topic_name(kRawIn), det_type);
    w_out = pub->create_datawriter(out_topic, runtime::writer_qos(runtime::QosPreset::kReliableState, tuning));
    // The second hop straight from the listener thread: one DriftEstimate of
    // `drones` drones (the size the filter sends), drift values that change
    // with every input so a reader can tell a new result from a repeat.
    in_reader.on_sample = [w_out, drones, &seq](const swarmsight_msgs::msg::DetectionArray& d) {
      swarmsight_msgs::msg::DriftEstimate m;
      m.header().stamp(d.header().stamp());
      m.header().frame_id("swarm");
      m.leader_id(1);
      m.leader_term(1);
      m.seq(++seq);
      for (uint32_t i = 1; i <= drones; ++i) {
        swarmsight_msgs::msg::DroneDrift dd;
        dd.drone_id(i);
        dd.drift().x(1e-3 * static_cast<double>(seq));
        dd.covariance().fill(0.01);
        m.drifts().push_back(dd);
      }
      w_out->write(&m);
    };
    r_in = sub->create_datareader(in_topic, runtime::reader_qos(runtime::QosPreset::kEvent, tuning), &in_reader,
                                  dds::StatusMask::data_available());
  }
  if (!r_out || (relay && (!r_in || !w_out))) {
    std::fprintf(stderr, "swarmsight_dds_relay: cannot create endpoints\n");
    return 1;
  }
  std::fprintf(stderr, "swarmsight_dds_relay: %s running\n", relay ? "relay" : "reader");
  int sig = 0;
  while (sig <= 0) {
    timespec ts{1, 0};
    sig = sigtimedwait(&stop, nullptr, &ts);
  }
  std::printf("summary raw %s: %llu in, %llu out-topic samples read\n", relay ? "relay" : "reader",
              static_cast<unsigned long long>(in_reader.count.load()),
              static_cast<unsigned long long>(out_reader.count.load()));
  std::fflush(stdout);
  r_out->set_listener(nullptr);
  if (r_in) r_in->set_listener(nullptr);
  sub->delete_contained_entities();
  pub->delete_contained_entities();
  p->delete_subscriber(sub);
  p->delete_publisher(pub);
  topics.reset();
  dds::DomainParticipantFactory::get_instance()->delete_participant(p);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || (std::strcmp(argv[1], "relay") != 0 && std::strcmp(argv[1], "reader") != 0)) {
    std::fprintf(stderr, "usage: swarmsight_dds_relay relay|reader [--drones N]\n");
    return 2;
  }
  uint32_t drones = 4;
  for (int i = 2; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--drones") == 0) drones = static_cast<uint32_t>(std::stoul(argv[i + 1]));
  try {
    return run(std::strcmp(argv[1], "relay") == 0, drones);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarmsight_dds_relay: %s\n", e.what());
    return 1;
  }
}
