#pragma once
// ros_discovery_info: how ROS 2 learns which nodes live in a DDS participant.
//
//   out: DDS topic "ros_discovery_info" (no "rt" prefix)  rmw_dds_common/msg/ParticipantEntitiesInfo
//        reliable, transient local, keep last 1 (the QoS rmw_fastrtps and rmw_cyclonedds use)
//
// Every rmw publishes one ParticipantEntitiesInfo per participant: the
// participant's GID and, per node, its namespace, name and the GIDs of its
// readers and writers. `ros2 node list` / `ros2 node info` are built from it.
// A container lists one node per component (namespace "/drone_<id>", name =
// the component's instance name) and one node "container" for its own ports.
//
// GID layout: the 16-byte DDS GUID (prefix + entity id) in Gid.data[16], as
// ROS 2 Iron, Jazzy, Kilted and Rolling define it (layout "iron", default).
// Humble's Gid is 24 bytes (GUID + 8 zero bytes) under the same type name:
// layout "humble" publishes that instead (container.ros_discovery_layout), so
// one swarm serves one of the two generations of ROS 2 tools (docs/ros2.md).
#include <fastdds/rtps/common/Guid.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <string>
#include <vector>

#include "swarmsight/msgs.hpp"

namespace swarmsight::runtime {

class TopicCache;

inline constexpr const char* kRosDiscoveryTopic = "ros_discovery_info";
/// The DDS type name every ROS 2 distribution uses for it (whatever the GID layout).
inline constexpr const char* kRosDiscoveryType = "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_";

enum class RosDiscoveryLayout {
  kIron,    ///< Gid = 16 bytes: Iron, Jazzy, Kilted, Rolling
  kHumble,  ///< Gid = 24 bytes (GUID + 8 zeros): Humble and earlier
};
/// "iron" | "humble"; throws std::invalid_argument otherwise.
RosDiscoveryLayout ros_discovery_layout_from_string(const std::string& s);

/// One ROS node as ros_discovery_info lists it.
struct RosNodeEndpoints {
  std::string node_namespace;  ///< absolute, e.g. "/drone_3"
  std::string node_name;       ///< e.g. "drift_estimator"
  std::vector<eprosima::fastrtps::rtps::GUID_t> readers;
  std::vector<eprosima::fastrtps::rtps::GUID_t> writers;
};

/// GUID -> Gid: the 12 prefix bytes then the 4 entity-id bytes.
rmw_dds_common::msg::Gid to_gid(const eprosima::fastrtps::rtps::GUID_t& guid);
/// Gid -> GUID (tests, tools).
eprosima::fastrtps::rtps::GUID_t from_gid(const rmw_dds_common::msg::Gid& gid);

rmw_dds_common::msg::ParticipantEntitiesInfo make_participant_entities_info(
    const eprosima::fastrtps::rtps::GUID_t& participant, const std::vector<RosNodeEndpoints>& nodes);
/// The same content in Humble's layout (each GID's 16 bytes, then 8 zero bytes).
rmw_dds_common_humble::msg::ParticipantEntitiesInfo to_humble(const rmw_dds_common::msg::ParticipantEntitiesInfo& info);

/// Writer QoS of ros_discovery_info: reliable, transient local, keep last 1.
eprosima::fastdds::dds::DataWriterQos ros_discovery_writer_qos();
/// Matching reader QoS (tests, tools).
eprosima::fastdds::dds::DataReaderQos ros_discovery_reader_qos();

/// Publishes a participant's ParticipantEntitiesInfo, again only when it changed.
class RosDiscoveryPublisher {
 public:
  RosDiscoveryPublisher(eprosima::fastdds::dds::Publisher* pub, TopicCache& topics,
                        RosDiscoveryLayout layout = RosDiscoveryLayout::kIron);
  ~RosDiscoveryPublisher();
  RosDiscoveryPublisher(const RosDiscoveryPublisher&) = delete;
  RosDiscoveryPublisher& operator=(const RosDiscoveryPublisher&) = delete;
  /// Returns true if it published (the content differs from the last publication).
  bool update(const rmw_dds_common::msg::ParticipantEntitiesInfo& info);
  uint64_t published() const { return published_; }
  eprosima::fastdds::dds::DataWriter* writer() const { return writer_; }

 private:
  eprosima::fastdds::dds::Publisher* pub_;
  RosDiscoveryLayout layout_;
  eprosima::fastdds::dds::Topic* own_topic_ = nullptr;  ///< humble: registered under ROS 2's type name
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  rmw_dds_common::msg::ParticipantEntitiesInfo last_;
  bool have_last_ = false;
  uint64_t published_ = 0;
};

}  // namespace swarmsight::runtime
