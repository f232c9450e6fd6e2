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
// ROS 2 Iron, Jazzy, Kilted and Rolling define it (layout "jazzy"; "iron" is an
// alias). Humble's Gid is 24 bytes (GUID + 8 zero bytes) under the same type
// name: layout "humble". Layout "auto" (default) reads the ros_discovery_info of
// the non-swarmsight participants on the domain (ROS 2 processes), finds which
// layout they write (detect_gid_layout) and writes that one; jazzy until a ROS 2
// participant is seen. One layout per participant: with both generations on one
// domain it keeps the first seen and warns (docs/ros2.md).
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/common/Guid.h>

#include "swarmsight/msgs.hpp"
#include "swarmsight/runtime/dds.hpp"

namespace swarmsight::runtime {

class TopicCache;

inline constexpr const char* kRosDiscoveryTopic = "ros_discovery_info";
/// The DDS type name every ROS 2 distribution uses for it (whatever the GID layout).
inline constexpr const char* kRosDiscoveryType = "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_";

enum class RosDiscoveryLayout {
  kJazzy,           ///< Gid = 16 bytes: Iron, Jazzy, Kilted, Rolling
  kIron = kJazzy,   ///< the same layout (first release with it)
  kHumble,          ///< Gid = 24 bytes (GUID + 8 zeros): Humble and earlier
};
/// "jazzy" | "iron" | "humble"; throws std::invalid_argument otherwise ("auto"
/// is not one layout: the container resolves it, see RosDiscoveryPublisher).
RosDiscoveryLayout ros_discovery_layout_from_string(const std::string& s);
const char* to_string(RosDiscoveryLayout l);

/// Which GID layout a serialized ParticipantEntitiesInfo (CDR with its 4-byte
/// encapsulation header, as on the wire) was written in: parsed once with
/// 16-byte and once with 24-byte GIDs; the layout under which the whole payload
/// is exactly one well-formed message (strings NUL-terminated, lengths in
/// bounds, at most 3 padding bytes left). nullopt if neither or both parse.
std::optional<RosDiscoveryLayout> detect_gid_layout(const uint8_t* data, size_t size);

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

/// Publishes a participant's ParticipantEntitiesInfo, again only when it (or
/// the layout) changed. The writer sends the bytes the generated type of the
/// chosen layout serializes, under ROS 2's one type name (a raw CDR type), so
/// one writer serves either layout; with `automatic` a reader of the same topic
/// watches the ROS 2 participants' messages and picks their layout.
class RosDiscoveryPublisher {
 public:
  /// `is_own_kind(prefix)`: true for the guid prefix (text form) of a swarmsight
  /// participant, whose messages say nothing about the ROS 2 tools (auto only).
  RosDiscoveryPublisher(eprosima::fastdds::dds::Publisher* pub, RosDiscoveryLayout layout, bool automatic = false,
                        std::function<bool(const std::string&)> is_own_kind = {});
  ~RosDiscoveryPublisher();
  RosDiscoveryPublisher(const RosDiscoveryPublisher&) = delete;
  RosDiscoveryPublisher& operator=(const RosDiscoveryPublisher&) = delete;
  /// Returns true if it published (the content or the layout differs from the last publication).
  bool update(const rmw_dds_common::msg::ParticipantEntitiesInfo& info);
  uint64_t published() const { return published_; }
  eprosima::fastdds::dds::DataWriter* writer() const { return writer_; }
  /// The layout the next publication uses.
  RosDiscoveryLayout layout() const { return layout_.load(); }
  /// Auto: ROS 2 participants seen per layout (for logs and tests).
  std::map<std::string, RosDiscoveryLayout> ros_participants() const;
  /// Auto: true once participants of both layouts were seen.
  bool mixed() const { return mixed_.load(); }

 private:
  class Listener;
  void on_remote(const std::string& prefix, RosDiscoveryLayout l);

  eprosima::fastdds::dds::Publisher* pub_;
  std::atomic<RosDiscoveryLayout> layout_;
  bool automatic_;
  std::function<bool(const std::string&)> is_own_kind_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  eprosima::fastdds::dds::Subscriber* sub_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::unique_ptr<Listener> listener_;
  mutable std::mutex mu_;
  std::map<std::string, RosDiscoveryLayout> seen_;
  std::atomic<bool> mixed_{false};
  rmw_dds_common::msg::ParticipantEntitiesInfo last_;
  RosDiscoveryLayout last_layout_ = RosDiscoveryLayout::kJazzy;
  bool have_last_ = false;
  uint64_t published_ = 0;
};

}  // namespace swarmsight::runtime
