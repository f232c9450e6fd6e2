#pragma once
// `swarmsight record`: subscribes to swarm topics and writes every sample's
// serialized bytes, untouched, to a rosbag2 bag, MCAP or sqlite3 storage
// (bag.hpp, mcap.hpp, docs/recording.md).
//
//   @tool record
//   in: /swarm/states            swarmsight_msgs/DroneState        [state]
//   in: /swarm/detections        swarmsight_msgs/DetectionArray    [event]
//   in: /swarm/observation_tasks swarmsight_msgs/ObservationTask   [command]
//   in: /swarm/task_status       swarmsight_msgs/TaskStatus        [event]
//   in: /swarm/drift             swarmsight_msgs/DriftEstimate     [reliable_state]
//   in: /swarm/leader            swarmsight_msgs/LeaderState       [reliable_state]
//   in: /drone_<id>/odometry     nav_msgs/Odometry                 [viz]  (--drones)
//   in: any other topic named or matched (glob) by --topics, subscribed when a writer is discovered
//   @endtool
//
// Readers use a pass-through type (the real type's DDS name, payload copied
// byte for byte), so what is stored is exactly what came over the wire,
// encapsulation header included: no deserialize/serialize round trip, and a
// topic of a type this build does not know is recorded too. The QoS a topic
// was offered with (reliability, durability, deadline, lifespan, liveliness
// of every discovered writer) goes into offered_qos_profiles, as rosbag2 does,
// so `ros2 bag play` republishes it alike.
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "swarmsight/bag/bag.hpp"
#include "swarmsight/runtime/participant.hpp"
#include "swarmsight/runtime/qos.hpp"

namespace swarmsight::bag {

struct RecorderOptions {
  std::string out;  ///< bag folder (must not exist or be empty)
  /// "mcap" (rosbag2's default since Iron: zstd chunks, message definitions,
  /// metadata version 9) or "sqlite3" (Humble's schema 3, metadata version 5).
  std::string storage = kStorageMcap;
  /// ROS topic names or globs ("/drone_*/odometry", "*" = every topic). Empty = the default set.
  std::vector<std::string> topics;
  std::vector<uint32_t> drones;  ///< adds /drone_<id>/odometry for each
  runtime::DdsConfig dds;        ///< transport, discovery, security (a container config's dds: block)
  uint32_t id = 0;               ///< this participant's id (USER_DATA, {id} in security paths)
};

/// The default topic list (the fixed swarm topics plus /drone_*/odometry).
std::vector<std::string> default_record_topics();

class Recorder {
 public:
  /// Creates the participant, the bag and the readers of every fixed topic.
  /// Throws BagError / params::ParamError / std::runtime_error.
  explicit Recorder(RecorderOptions opts);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Subscribes to topics discovered since the last call that match a glob,
  /// refreshes offered QoS and commits the bag (sqlite3: a transaction; MCAP:
  /// the open chunk is written whole). Call about once a second.
  void poll();
  /// Per topic: (ROS name, messages so far).
  std::vector<std::pair<std::string, uint64_t>> counts() const;
  uint64_t total() const;
  /// Deletes the readers, then finalises the bag (metadata.yaml). Idempotent.
  BagMetadata stop();
  const std::string& dir() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swarmsight::bag
