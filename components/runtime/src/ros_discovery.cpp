#include "swarmsight/runtime/ros_discovery.hpp"

#include <cstring>
#include <stdexcept>

#include "swarmsight/runtime/component.hpp"

namespace swarmsight::runtime {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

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

RosDiscoveryPublisher::RosDiscoveryPublisher(dds::Publisher* pub, TopicCache& topics) : pub_(pub) {
  dds::TypeSupport type(new msgs::Traits<rmw_dds_common::msg::ParticipantEntitiesInfo>::PubSubType());
  dds::Topic* topic = topics.get(kRosDiscoveryTopic, type);
  writer_ = pub_->create_datawriter(topic, ros_discovery_writer_qos());
  if (!writer_) throw std::runtime_error("cannot create the ros_discovery_info writer");
}

RosDiscoveryPublisher::~RosDiscoveryPublisher() {
  if (writer_) pub_->delete_datawriter(writer_);
}

bool RosDiscoveryPublisher::update(const rmw_dds_common::msg::ParticipantEntitiesInfo& info) {
  if (have_last_ && info == last_) return false;
  if (!writer_->write(const_cast<rmw_dds_common::msg::ParticipantEntitiesInfo*>(&info))) return false;
  last_ = info;
  have_last_ = true;
  ++published_;
  return true;
}

}  // namespace swarmsight::runtime
