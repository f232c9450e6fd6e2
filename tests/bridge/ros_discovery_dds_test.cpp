// ros_discovery_info from a real container process, read by a plain Fast DDS
// reader: node names, and reader/writer GIDs equal to the GUIDs of the
// endpoints that DDS discovery reports for the same container.
#include <gtest/gtest.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <map>
#include <mutex>
#include <set>

#include "container_test.hpp"
#include "swarmsight/runtime/ros_discovery.hpp"

namespace swarmsight::testing {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;
using rmw_dds_common::msg::ParticipantEntitiesInfo;

/// A participant that records every remote endpoint DDS discovery announces (GUID -> topic).
class EndpointRecorder : public dds::DomainParticipantListener {
 public:
  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    std::lock_guard<std::mutex> l(mu_);
    writers_[info.info.guid()] = info.info.topicName().to_string();
  }
  void on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status != rtps::ReaderDiscoveryInfo::DISCOVERED_READER) return;
    std::lock_guard<std::mutex> l(mu_);
    readers_[info.info.guid()] = info.info.topicName().to_string();
  }
  std::string writer_topic(const rtps::GUID_t& g) {
    std::lock_guard<std::mutex> l(mu_);
    auto it = writers_.find(g);
    return it == writers_.end() ? "" : it->second;
  }
  std::string reader_topic(const rtps::GUID_t& g) {
    std::lock_guard<std::mutex> l(mu_);
    auto it = readers_.find(g);
    return it == readers_.end() ? "" : it->second;
  }

 private:
  std::mutex mu_;
  std::map<rtps::GUID_t, std::string> writers_, readers_;
};

template <class Info = ParticipantEntitiesInfo>
class InfoReader : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* r) override {
    Info m;
    dds::SampleInfo si;
    while (r->take_next_sample(&m, &si) == ReturnCode_t::RETCODE_OK)
      if (si.valid_data) {
        std::lock_guard<std::mutex> l(mu_);
        samples_.push_back(m);
      }
  }
  std::vector<Info> samples() {
    std::lock_guard<std::mutex> l(mu_);
    return samples_;
  }

 private:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  std::mutex mu_;
  std::vector<Info> samples_;
};

class RosDiscoveryDds : public ContainerTest {};

TEST_F(RosDiscoveryDds, ComponentsAreNodesWithTheirRealEndpointGids) {
  const auto cfg = write_config("drone.yaml", R"(
container: {leader: "off", status_period_s: 1}
components:
  - component: state_publisher
    params: {source: hover, rate_hz: 20}
  - component: swarm_monitor
    name: monitor
)");
  EndpointRecorder recorder;
  runtime::DdsConfig dc;
  dc.domain_id = unique_domain();
  auto* p = runtime::create_participant(dc, "ros_graph_probe", {9998, false, "tool"}, &recorder);
  auto* sub = p->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  auto topics = std::make_unique<runtime::TopicCache>(p);
  // The info reader joins after the container is up: transient local is what delivers it.
  start_drone(4, cfg);
  TestParticipant tp("states_probe");
  Probe<swarmsight_msgs::msg::DroneState> states(tp, "/swarm/states", runtime::QosPreset::kState);
  ASSERT_TRUE(states.wait_for([](const auto& s) { return !s.empty(); }, std::chrono::seconds(10))) << log_of(4);

  dds::TypeSupport type(new rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType());
  auto* topic = topics->get(runtime::kRosDiscoveryTopic, type);
  InfoReader<> listener;
  auto* reader = sub->create_datareader(topic, runtime::ros_discovery_reader_qos(), &listener);
  ASSERT_NE(reader, nullptr);
  ASSERT_TRUE(wait_until([&] { return !listener.samples().empty(); }, std::chrono::seconds(10))) << log_of(4);
  const auto info = listener.samples().back();
  EXPECT_EQ(type.get_type_name(), "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_");

  std::map<std::string, rmw_dds_common::msg::NodeEntitiesInfo> nodes;
  for (const auto& n : info.node_entities_info_seq()) {
    EXPECT_EQ(n.node_namespace().to_string(), "/drone_4");
    nodes[n.node_name().to_string()] = n;
  }
  ASSERT_EQ(nodes.size(), 3u);
  ASSERT_TRUE(nodes.count("container") && nodes.count("state_publisher") && nodes.count("monitor"));

  const rtps::GUID_t participant = runtime::from_gid(info.gid());
  EXPECT_EQ(participant.entityId, rtps::c_EntityId_RTPSParticipant);
  // Every listed GID is a real endpoint of that participant, on the topic the component uses.
  auto writer_topic = [&](const rmw_dds_common::msg::Gid& g) {
    std::string t;
    wait_until([&] { return !(t = recorder.writer_topic(runtime::from_gid(g))).empty(); }, std::chrono::seconds(5));
    return t;
  };
  auto reader_topic = [&](const rmw_dds_common::msg::Gid& g) {
    std::string t;
    wait_until([&] { return !(t = recorder.reader_topic(runtime::from_gid(g))).empty(); }, std::chrono::seconds(5));
    return t;
  };
  // Topic endpoints of a node, and how many parameter-service endpoints (rq/ readers, rr/
  // writers: six services per node) it lists besides.
  auto split = [](const std::vector<std::string>& topics, const char* service_prefix, size_t* services) {
    std::set<std::string> rest;
    *services = 0;
    for (const auto& t : topics) {
      if (t.rfind(service_prefix, 0) == 0) ++*services;
      else rest.insert(t);
    }
    return rest;
  };
  auto writer_topics = [&](const rmw_dds_common::msg::NodeEntitiesInfo& n) {
    std::vector<std::string> out;
    for (const auto& g : n.writer_gid_seq()) {
      EXPECT_EQ(runtime::from_gid(g).guidPrefix, participant.guidPrefix);
      out.push_back(writer_topic(g));
    }
    return out;
  };
  auto reader_topics = [&](const rmw_dds_common::msg::NodeEntitiesInfo& n) {
    std::vector<std::string> out;
    for (const auto& g : n.reader_gid_seq()) out.push_back(reader_topic(g));
    return out;
  };
  size_t services = 0;
  const auto& sp = nodes["state_publisher"];
  EXPECT_EQ(split(writer_topics(sp), "rr/drone_4/state_publisher/", &services), std::set<std::string>{"rt/swarm/states"});
  EXPECT_EQ(services, 6u);
  EXPECT_TRUE(split(reader_topics(sp), "rq/drone_4/state_publisher/", &services).empty());  // source hover: no VIO reader
  EXPECT_EQ(services, 6u);
  const auto& mon = nodes["monitor"];
  const auto mon_topics = split(reader_topics(mon), "rq/drone_4/monitor/", &services);
  EXPECT_TRUE(mon_topics.count("rt/swarm/states"));
  EXPECT_EQ(services, 6u);
  const auto& ct = nodes["container"];
  EXPECT_EQ(split(writer_topics(ct), "rr/drone_4/container/", &services),
            (std::set<std::string>{"rt/swarm/status", "rt/rosout", "rt/parameter_events"}));
  EXPECT_EQ(services, 6u);
  // Published once: nothing changed after start-up.
  EXPECT_EQ(listener.samples().size(), 1u);

  sub->delete_datareader(reader);
  topics.reset();
  p->delete_subscriber(sub);
  dds::DomainParticipantFactory::get_instance()->delete_participant(p);
}

// The publisher writes again only when the content changed; a reader keeps the latest.
TEST(RosDiscoveryPublisher, RepublishesOnlyOnChange) {
  unique_domain();
  TestParticipant writer_side("discovery_writer");
  TestParticipant reader_side("discovery_reader");
  runtime::RosDiscoveryPublisher pub(writer_side.publisher(), runtime::RosDiscoveryLayout::kJazzy);
  const auto p = writer_side.participant()->guid();
  rtps::GUID_t w = p;
  w.entityId = 0x00000103;
  const auto one = runtime::make_participant_entities_info(p, {{"/drone_1", "a", {}, {w}}});
  const auto two = runtime::make_participant_entities_info(p, {{"/drone_1", "a", {}, {w}}, {"/drone_1", "b", {}, {}}});
  EXPECT_TRUE(pub.update(one));
  EXPECT_FALSE(pub.update(one));
  EXPECT_TRUE(pub.update(two));
  EXPECT_EQ(pub.published(), 2u);
  // Transient local, keep last 1: a reader joining now gets the latest content only.
  dds::TypeSupport type(new rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType());
  auto* topic = reader_side.topics().get(runtime::kRosDiscoveryTopic, type);
  InfoReader<> listener;
  auto* reader = reader_side.subscriber()->create_datareader(topic, runtime::ros_discovery_reader_qos(), &listener);
  ASSERT_NE(reader, nullptr);
  ASSERT_TRUE(wait_until([&] { return !listener.samples().empty(); }, std::chrono::seconds(10)));
  // A new change reaches the matched reader live.
  const auto three = runtime::make_participant_entities_info(p, {{"/drone_1", "c", {}, {}}});
  EXPECT_TRUE(pub.update(three));
  ASSERT_TRUE(wait_until([&] { return listener.samples().size() >= 2; }, std::chrono::seconds(10)));
  const auto got = listener.samples();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].node_entities_info_seq().size(), 2u);  // "two", not "one"
  EXPECT_EQ(got[1].node_entities_info_seq()[0].node_name().to_string(), "c");
  reader_side.subscriber()->delete_datareader(reader);
}

// container.ros_discovery_layout: humble: the same content with Humble's 24-byte GIDs,
// under ROS 2's one type name, read here the way a Humble rmw would.
TEST_F(RosDiscoveryDds, HumbleLayoutUnderTheRos2TypeName) {
  const auto cfg = write_config("drone.yaml", R"(
container: {leader: "off", status_period_s: 0, ros_discovery_layout: humble}
components:
  - component: state_publisher
    params: {source: hover, rate_hz: 20}
)");
  EndpointRecorder recorder;
  runtime::DdsConfig dc;
  dc.domain_id = unique_domain();
  auto* p = runtime::create_participant(dc, "humble_graph_probe", {9997, false, "tool"}, &recorder);
  auto* sub = p->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  dds::TypeSupport type(new rmw_dds_common_humble::msg::ParticipantEntitiesInfoPubSubType());
  ASSERT_EQ(p->register_type(type, runtime::kRosDiscoveryType), ReturnCode_t::RETCODE_OK);
  auto* topic = p->create_topic(runtime::kRosDiscoveryTopic, runtime::kRosDiscoveryType, dds::TOPIC_QOS_DEFAULT);
  InfoReader<rmw_dds_common_humble::msg::ParticipantEntitiesInfo> listener;
  auto* reader = sub->create_datareader(topic, runtime::ros_discovery_reader_qos(), &listener);
  start_drone(3, cfg);
  ASSERT_TRUE(wait_until([&] { return !listener.samples().empty(); }, std::chrono::seconds(10))) << log_of(3);
  const auto info = listener.samples().back();
  for (int i = 12; i < 16; ++i) EXPECT_EQ(info.gid().data()[i], rtps::c_EntityId_RTPSParticipant.value[i - 12]);
  for (int i = 16; i < 24; ++i) EXPECT_EQ(info.gid().data()[i], 0);
  std::set<std::string> names;
  for (const auto& n : info.node_entities_info_seq()) names.insert(n.node_name().to_string());
  EXPECT_EQ(names, (std::set<std::string>{"container", "state_publisher"}));
  sub->delete_datareader(reader);
  p->delete_topic(topic);
  p->delete_subscriber(sub);
  dds::DomainParticipantFactory::get_instance()->delete_participant(p);
}

// container.ros_discovery_layout: auto (the default). Before any ROS 2
// participant is on the domain the container writes Jazzy's 16-byte GIDs; when
// a participant that is not swarmsight's (no swarmsight USER_DATA, like every
// rmw) publishes its own ros_discovery_info in Humble's 24-byte layout, the
// container follows within its 1 s check and a Humble reader lists its nodes.
TEST_F(RosDiscoveryDds, AutoLayoutFollowsTheRosParticipantsItDiscovers) {
  const auto cfg = write_config("drone.yaml", R"(
container: {leader: "off", status_period_s: 0}
components:
  - component: state_publisher
    params: {source: hover, rate_hz: 20}
)");
  // A swarmsight participant that reads Jazzy's layout (it does not count as ROS 2).
  TestParticipant jazzy_side("jazzy_graph_probe");
  dds::TypeSupport jtype(new rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType());
  InfoReader<> jazzy;
  auto* jreader = jazzy_side.subscriber()->create_datareader(
      jazzy_side.topics().get(runtime::kRosDiscoveryTopic, jtype), runtime::ros_discovery_reader_qos(), &jazzy);
  start_drone(3, cfg);
  auto names_of = [](const auto& info) {
    std::set<std::string> names;
    for (const auto& n : info.node_entities_info_seq()) names.insert(n.node_name().to_string());
    return names;
  };
  ASSERT_TRUE(wait_until(
      [&] {
        const auto v = jazzy.samples();
        return !v.empty() && names_of(v.back()).count("state_publisher");
      },
      std::chrono::seconds(10)))
      << log_of(3);

  // "ROS 2 Humble": a plain participant, USER_DATA "enclave=/;" as rmw_fastrtps writes it.
  runtime::DdsConfig dc;
  auto q = runtime::participant_qos(dc, "ros2_humble_tool", {0, false, "tool"});
  const std::string enclave = "enclave=/;";
  q.user_data().data_vec(std::vector<rtps::octet>(enclave.begin(), enclave.end()));
  auto* ros = dds::DomainParticipantFactory::get_instance()->create_participant(runtime::effective_domain_id(dc), q);
  ASSERT_NE(ros, nullptr);
  dds::TypeSupport htype(new rmw_dds_common_humble::msg::ParticipantEntitiesInfoPubSubType());
  ASSERT_EQ(ros->register_type(htype, runtime::kRosDiscoveryType), ReturnCode_t::RETCODE_OK);
  auto* htopic = ros->create_topic(runtime::kRosDiscoveryTopic, runtime::kRosDiscoveryType, dds::TOPIC_QOS_DEFAULT);
  auto* hpub = ros->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  auto* hsub = ros->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  InfoReader<rmw_dds_common_humble::msg::ParticipantEntitiesInfo> humble;
  auto* hreader = hsub->create_datareader(htopic, runtime::ros_discovery_reader_qos(), &humble);
  auto* hwriter = hpub->create_datawriter(htopic, runtime::ros_discovery_writer_qos());
  ASSERT_NE(hwriter, nullptr);
  rtps::GUID_t listener_writer = ros->guid();
  listener_writer.entityId = 0x00000103;
  auto own = runtime::to_humble(
      runtime::make_participant_entities_info(ros->guid(), {{"/", "listener", {}, {listener_writer}}}));
  ASSERT_TRUE(hwriter->write(&own));

  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& info : humble.samples())
          if (names_of(info).count("state_publisher")) return true;
        return false;
      },
      std::chrono::seconds(10)))
      << log_of(3);
  for (const auto& info : humble.samples()) {
    if (!names_of(info).count("state_publisher")) continue;
    for (int i = 16; i < 24; ++i) EXPECT_EQ(info.gid().data()[i], 0);
    EXPECT_EQ(names_of(info), (std::set<std::string>{"container", "state_publisher"}));
  }
  EXPECT_NE(log_of(3).find("GID layout humble"), std::string::npos) << log_of(3);

  hsub->delete_datareader(hreader);
  hpub->delete_datawriter(hwriter);
  ros->delete_subscriber(hsub);
  ros->delete_publisher(hpub);
  ros->delete_topic(htopic);
  dds::DomainParticipantFactory::get_instance()->delete_participant(ros);
  jazzy_side.subscriber()->delete_datareader(jreader);
}

}  // namespace
}  // namespace swarmsight::testing
