#include "swarmsight/runtime/ros_discovery.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "swarmsight/runtime/component.hpp"

namespace swarmsight::runtime {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

rmw_dds_common::msg::Gid to_gid(const rtps::GUID_t& guid) {
  static_assert(rtps::GuidPrefix_t::size + rtps::EntityId_t::size == 16, "a GUID is 16 bytes");
  rmw_dds_common::msg::Gid g;
  auto& d = g.data();
  d.fill(0);
  std::memcpy(d.data(), guid.guidPrefix.value, rtps::GuidPrefix_t::size);
  std::memcpy(d.data() + rtps::GuidPrefix_t::size, guid.entityId.value, rtps::EntityId_t::size);
  return g;
}

rtps::GUID_t from_gid(const rmw_dds_common::msg::Gid& gid) {
  rtps::GUID_t guid;
  std::memcpy(guid.guidPrefix.value, gid.data().data(), rtps::GuidPrefix_t::size);
  std::memcpy(guid.entityId.value, gid.data().data() + rtps::GuidPrefix_t::size, rtps::EntityId_t::size);
  return guid;
}

RosDiscoveryLayout ros_discovery_layout_from_string(const std::string& s) {
  if (s == "iron") return RosDiscoveryLayout::kIron;
  if (s == "humble") return RosDiscoveryLayout::kHumble;
  throw std::invalid_argument("ros_discovery_info layout '" + s + "': one of {iron, humble}");
}

namespace {
rmw_dds_common_humble::msg::Gid humble_gid(const rmw_dds_common::msg::Gid& g) {
  rmw_dds_common_humble::msg::Gid h;
  h.data().fill(0);
  std::copy(g.data().begin(), g.data().end(), h.data().begin());
  return h;
}
}  // namespace

rmw_dds_common_humble::msg::ParticipantEntitiesInfo to_humble(
    const rmw_dds_common::msg::ParticipantEntitiesInfo& info) {
  rmw_dds_common_humble::msg::ParticipantEntitiesInfo h;
  h.gid(humble_gid(info.gid()));
  for (const auto& n : info.node_entities_info_seq()) {
    rmw_dds_common_humble::msg::NodeEntitiesInfo hn;
    hn.node_namespace(n.node_namespace());
    hn.node_name(n.node_name());
    for (const auto& g : n.reader_gid_seq()) hn.reader_gid_seq().push_back(humble_gid(g));
    for (const auto& g : n.writer_gid_seq()) hn.writer_gid_seq().push_back(humble_gid(g));
    h.node_entities_info_seq().push_back(std::move(hn));
  }
  return h;
}

rmw_dds_common::msg::ParticipantEntitiesInfo make_participant_entities_info(
    const rtps::GUID_t& participant, const std::vector<RosNodeEndpoints>& nodes) {
  rmw_dds_common::msg::ParticipantEntitiesInfo info;
  info.gid(to_gid(participant));
  for (const auto& n : nodes) {
    rmw_dds_common::msg::NodeEntitiesInfo ni;
    // string<256> on the wire: a longer name would make every reader drop the sample.
    if (n.node_namespace.size() > 256 || n.node_name.size() > 256)
      throw std::invalid_argument("ros_discovery_info: node name longer than 256 characters: " + n.node_name);
    ni.node_namespace(n.node_namespace);
    ni.node_name(n.node_name);
    for (const auto& g : n.readers) ni.reader_gid_seq().push_back(to_gid(g));
    for (const auto& g : n.writers) ni.writer_gid_seq().push_back(to_gid(g));
    info.node_entities_info_seq().push_back(std::move(ni));
  }
  return info;
}

dds::DataWriterQos ros_discovery_writer_qos() {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  return q;
}

dds::DataReaderQos ros_discovery_reader_qos() {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  return q;
}

RosDiscoveryPublisher::RosDiscoveryPublisher(dds::Publisher* pub, TopicCache& topics, RosDiscoveryLayout layout)
    : pub_(pub), layout_(layout) {
  dds::Topic* topic = nullptr;
  if (layout_ == RosDiscoveryLayout::kIron) {
    dds::TypeSupport type(new msgs::Traits<rmw_dds_common::msg::ParticipantEntitiesInfo>::PubSubType());
    topic = topics.get(kRosDiscoveryTopic, type);
  } else {
    // Humble's struct under ROS 2's type name (its generated name says rmw_dds_common_humble).
    auto* participant = const_cast<dds::DomainParticipant*>(pub_->get_participant());
    dds::TypeSupport type(new rmw_dds_common_humble::msg::ParticipantEntitiesInfoPubSubType());
    if (participant->register_type(type, kRosDiscoveryType) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error(std::string("cannot register ") + kRosDiscoveryType + " (humble layout)");
    topic = own_topic_ = participant->create_topic(kRosDiscoveryTopic, kRosDiscoveryType, dds::TOPIC_QOS_DEFAULT);
  }
  if (!topic) throw std::runtime_error("cannot create the ros_discovery_info topic");
  auto qos = ros_discovery_writer_qos();
  // Iron and later announce the type hash; Humble has none (and its 24-byte Gid is another type).
  if (layout_ == RosDiscoveryLayout::kIron)
    announce_type_hash(qos, msgs::Traits<rmw_dds_common::msg::ParticipantEntitiesInfo>::type_hash());
  writer_ = pub_->create_datawriter(topic, qos);
  if (!writer_) throw std::runtime_error("cannot create the ros_discovery_info writer");
}

RosDiscoveryPublisher::~RosDiscoveryPublisher() {
  if (writer_) pub_->delete_datawriter(writer_);
  if (own_topic_) const_cast<dds::DomainParticipant*>(pub_->get_participant())->delete_topic(own_topic_);
}

bool RosDiscoveryPublisher::update(const rmw_dds_common::msg::ParticipantEntitiesInfo& info) {
  if (have_last_ && info == last_) return false;
  bool ok = false;
  if (layout_ == RosDiscoveryLayout::kIron) {
    ok = writer_->write(const_cast<rmw_dds_common::msg::ParticipantEntitiesInfo*>(&info));
  } else {
    auto h = to_humble(info);
    ok = writer_->write(&h);
  }
  if (!ok) return false;
  last_ = info;
  have_last_ = true;
  ++published_;
  return true;
}

}  // namespace swarmsight::runtime
