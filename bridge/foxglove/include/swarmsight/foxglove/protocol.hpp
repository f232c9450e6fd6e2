#pragma once
// The Foxglove WebSocket protocol (subprotocol "foxglove.websocket.v1",
// github.com/foxglove/ws-protocol docs/spec.md), the server side, pure: JSON
// text messages, binary frames, the channel table and per-client state with a
// bounded send queue. No sockets and no DDS here (foxglove_bridge_component.cpp
// is the glue), so everything is unit-tested.
//
// What the bridge serves: one channel per ROS topic, encoding "cdr",
// schemaEncoding "ros2msg" with the full concatenated definition of the type
// (swarmsight::ros2::full_message_definition, the same text the MCAP writer
// embeds). Message payloads are the CDR bytes as they came over DDS
// (encapsulation header included, as ROS 2 bags and foxglove_bridge carry them).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace swarmsight::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

/// Binary opcodes, server -> client.
enum class ServerOp : uint8_t { kMessageData = 1, kTime = 2 };

struct Channel {
  uint32_t id = 0;
  std::string topic;        ///< ROS name, "/swarm/states"
  std::string ros_type;     ///< "swarmsight_msgs/msg/DroneState"
  std::string schema_name;  ///< "swarmsight_msgs/msg/DroneState" (as foxglove_bridge names ROS 2 schemas)
  std::string schema;       ///< full ros2msg definition
};

/// Topic -> channel, ids from 1 in order of addition, never reused.
class ChannelTable {
 public:
  /// Adds a channel for `topic` of `ros_type`; nullopt (nothing added) if the
  /// type's definition is not embedded in this build or the topic is already there.
  std::optional<Channel> add(const std::string& topic, const std::string& ros_type);
  /// Removes the channel of `topic`; returns its id (0 if there was none).
  uint32_t remove(const std::string& topic);
  const Channel* find(uint32_t id) const;
  const Channel* find_topic(const std::string& topic) const;
  std::vector<Channel> all() const;

 private:
  uint32_t next_id_ = 1;
  std::map<uint32_t, Channel> by_id_;
};

// ---- server -> client JSON ----
std::string server_info_json(const std::string& name, bool sim_time, const std::string& session_id);
std::string advertise_json(const std::vector<Channel>& channels);
std::string unadvertise_json(const std::vector<uint32_t>& channel_ids);
enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };
std::string status_json(StatusLevel level, const std::string& message);

// ---- server -> client binary ----
/// opcode 1 | uint32 LE subscription id | uint64 LE receive timestamp [ns] | payload.
std::vector<uint8_t> message_data_frame(uint32_t subscription_id, uint64_t receive_time_ns, const uint8_t* payload,
                                        size_t size);
/// opcode 2 | uint64 LE timestamp [ns].
std::vector<uint8_t> time_frame(uint64_t time_ns);

// ---- client -> server JSON ----
struct Subscribe {
  struct One {
    uint32_t id = 0;  ///< client-chosen subscription id
    uint32_t channel_id = 0;
  };
  std::vector<One> subscriptions;
};
struct Unsubscribe {
  std::vector<uint32_t> subscription_ids;
};
/// An op the bridge does not serve (advertise by the client, getParameters,
/// ...): answered with a warning status, not an error.
struct Unsupported {
  std::string op;
};
using ClientMessage = std::variant<Subscribe, Unsubscribe, Unsupported>;
/// Parses a text frame; throws std::invalid_argument with a message fit for a
/// status reply (not JSON, no "op", wrong field types).
ClientMessage parse_client_message(const std::string& text);

/// `rosgraph_msgs/msg/Clock` CDR (encapsulation + int32 sec + uint32 nanosec) -> ns;
/// nullopt if too short, a non-CDR encapsulation, or a negative time.
std::optional<uint64_t> clock_cdr_to_ns(const uint8_t* data, size_t size);

/// One outgoing frame.
struct Frame {
  bool binary = false;
  std::vector<uint8_t> bytes;
};

/// A client's send queue: bounded in frames and bytes; when full the OLDEST
/// frames go (a slow client sees gaps, never a growing delay, and never slows
/// the others). Control frames (advertise, status) are kept: only message
/// data is dropped.
class SendQueue {
 public:
  SendQueue(size_t max_frames, size_t max_bytes) : max_frames_(max_frames), max_bytes_(max_bytes) {}
  /// Queues `f`; returns how many frames were dropped to make room.
  size_t push(Frame f, bool droppable = true);
  std::optional<Frame> pop();
  size_t size() const { return q_.size(); }
  size_t bytes() const { return bytes_; }
  uint64_t dropped() const { return dropped_; }

 private:
  struct Item {
    Frame f;
    bool droppable;
  };
  size_t max_frames_, max_bytes_;
  std::deque<Item> q_;
  size_t bytes_ = 0;
  uint64_t dropped_ = 0;
};

/// The per-client protocol state: its subscriptions.
class ClientState {
 public:
  /// Applies a parsed message against `channels`; returns the status messages
  /// to send back (e.g. unknown channel), empty when all went well.
  std::vector<std::string> apply(const ClientMessage& m, const ChannelTable& channels);
  /// Subscription ids of this client on `channel_id`.
  std::vector<uint32_t> subscriptions_of(uint32_t channel_id) const;
  /// Drops subscriptions of a removed channel.
  void channel_removed(uint32_t channel_id);
  size_t subscription_count() const { return subs_.size(); }

 private:
  std::map<uint32_t, uint32_t> subs_;  ///< subscription id -> channel id
};

}  // namespace swarmsight::foxglove
