#pragma once
// One process per drone: one DDS participant (drone id in USER_DATA), the
// components listed in its config loaded into it, executor thread(s), and an
// orderly shutdown. See docs/architecture.md ("Container config") for the file
// format; every key is validated and an unknown key is an error naming it.
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "swarmsight/runtime/clock.hpp"
#include "swarmsight/runtime/component.hpp"
#include "swarmsight/runtime/dds.hpp"
#include "swarmsight/runtime/discovery_listener.hpp"
#include "swarmsight/runtime/executor.hpp"
#include "swarmsight/runtime/participant.hpp"
#include "swarmsight/runtime/ros_discovery.hpp"
#include "swarmsight/runtime/status_throttle.hpp"
#include "swarmsight/runtime/topic_cache.hpp"

namespace swarmsight::runtime {

class RosDiscoveryPublisher;
class RosoutPublisher;
class ParameterEventPublisher;
class ParameterServer;

/// The container's shutdown line about discovery. Peers leave first at
/// shutdown, so it reports the best seen, not the count at the end:
/// "discovery knew all 47 peers (3.1 s after start)" when all were known at
/// once (complete_at_s >= 0), else "discovery knew at most 16 of 47 peers (INCOMPLETE)".
std::string discovery_summary(size_t max_known, size_t expected, double complete_at_s);

struct ContainerSettings {
  std::string on_load_error = "exit";  ///< exit: a failed component stops the container; continue: run without it
  std::string log_level = "info";      ///< default for components without their own
  bool use_sim_time = false;           ///< follow /clock (ROS 2 convention)
  /// off: leader-only components stay inactive; on: active from the start
  /// (a fixed leader); election: a leader_election component decides.
  std::string leader = "election";
  bool can_lead = true;                ///< announced in USER_DATA
  double status_period_s = 1.0;        ///< ComponentStatus on /swarm/status [s]; 0 = off
  /// > 0: between looks (status_period_s), a component's status goes out only
  /// when it is news (StatusThrottle: activity, counter names, a counter that
  /// started or stopped changing), else once per heartbeat [s]; 0 = every look.
  double status_heartbeat_s = 0.0;
  std::string role = "drone";          ///< drone | sim | tool (announced in USER_DATA)
  /// Components take a drone's swarm outputs only from the participant that
  /// announces that drone (Component::sent_by_drone, docs/security.md).
  bool bind_senders = false;
  /// Publish rmw_dds_common ParticipantEntitiesInfo on "ros_discovery_info" so the
  /// components show up in `ros2 node list` (see ros_discovery.hpp).
  bool ros_discovery_info = true;
  /// GID layout of ros_discovery_info: auto (follow the ROS 2 participants seen;
  /// jazzy until one is) | jazzy (16 bytes: Iron, Jazzy and later; "iron" is an
  /// alias) | humble (24 bytes). See ros_discovery.hpp.
  std::string ros_discovery_layout = "auto";
  /// ROS namespace of the container's nodes; empty = "/drone_<id>". The launcher
  /// gives its support containers "/sim" and "/tools", so node names never collide.
  std::string node_namespace;
  /// The container's own node (its /swarm/status writer, /clock reader).
  std::string node_name = "container";
  /// Every log line of the components on /rosout as rcl_interfaces/msg/Log (rosout.hpp).
  bool rosout = true;
  /// ROS 2 parameter services on every node and /parameter_events (parameter_server.hpp):
  /// 12 endpoints per node, which every other participant discovers.
  bool parameter_services = true;

  template <class V>
  void visit(V& v) {
    v("on_load_error", on_load_error, "", "what a failed component does", params::one_of({"exit", "continue"}));
    v("log_level", log_level, "", "default log level",
      params::one_of({"trace", "debug", "info", "warn", "error", "off"}));
    v("use_sim_time", use_sim_time, "", "follow /clock");
    v("leader", leader, "", "who activates leader-only components", params::one_of({"off", "on", "election"}));
    v("can_lead", can_lead, "", "this drone may become leader");
    v("status_period_s", status_period_s, "s", "component status period (0 = off)", params::range(0, 3600));
    v("status_heartbeat_s", status_heartbeat_s, "s",
      "longest time between two statuses of a component without news (0 = every period)", params::range(0, 3600));
    v("role", role, "", "participant role", params::one_of({"drone", "sim", "tool"}));
    v("bind_senders", bind_senders, "",
      "take a drone's states, leader announcements, drift, snapshots, tasks and statuses only from the participant "
      "announcing that drone id in USER_DATA");
    v("ros_discovery_info", ros_discovery_info, "", "announce components as ROS 2 nodes");
    v("ros_discovery_layout", ros_discovery_layout, "", "GID layout of ros_discovery_info (ROS 2 generation)",
      params::one_of({"auto", "jazzy", "iron", "humble"}));
    v("node_namespace", node_namespace, "", "ROS namespace of the container's nodes (empty: /drone_<id>)");
    v("node_name", node_name, "", "ROS node name of the container itself");
    v("rosout", rosout, "", "publish log lines on /rosout");
    v("parameter_services", parameter_services, "", "serve ROS 2 parameter services and /parameter_events");
  }
};

struct ComponentSpec {
  std::string component;  ///< registered name = library libswarmsight_<component>.so
  std::string name;       ///< instance name (default: component)
  std::string log_level;  ///< empty: the container's
  bool dedicated_thread = false;
  YAML::Node params;
};

struct ContainerConfig {
  std::string source = "<inline>";  ///< file the config came from (for messages)
  uint32_t drone_id = 0;
  ContainerSettings settings;
  DdsConfig dds;
  std::vector<ComponentSpec> components;
  /// `remap:` ROS-style topic remapping for every component of the container, "~"
  /// expanded on both sides (from -> to); both names validated as ROS topic names.
  std::map<std::string, std::string> remap;

  /// The ROS namespace of this container's nodes ("/drone_<id>" unless set).
  std::string ros_namespace() const;

  /// Parses and validates; throws params::ParamError naming file, key, value and rule.
  static ContainerConfig from_yaml(const YAML::Node& root, const std::string& source, uint32_t drone_id);
  static ContainerConfig from_file(const std::string& path, uint32_t drone_id);
};

class Container {
 public:
  explicit Container(ContainerConfig cfg);
  ~Container();
  Container(const Container&) = delete;
  Container& operator=(const Container&) = delete;

  /// Loads and constructs every component. With on_load_error = exit the first
  /// failure throws LoadError("component 'x': <reason>"); with continue it is
  /// logged and listed in failures().
  void load();
  /// Starts the executors (and, with leader = on, activates leader-only components).
  void start();
  /// on_shutdown() of every component, then stops executors and tears down DDS.
  /// Idempotent.
  void shutdown();

  const std::vector<std::string>& failures() const { return failures_; }
  Component* find(const std::string& instance_name) const;
  const std::vector<std::unique_ptr<Component>>& components() const { return components_; }
  eprosima::fastdds::dds::DomainParticipant* participant() const { return participant_; }
  Clock& clock() { return clock_; }
  const ContainerConfig& config() const { return cfg_; }

  /// Activates (leader) or deactivates every leader-only component.
  void set_leader(bool leader, uint64_t term);
  bool is_leader() const { return leader_; }

 private:
  class ClockListener;
  void publish_status();
  /// Wall-time loop (its own thread: sim time may not run yet): compares the
  /// live swarmsight peers with dds.swarm_size and warns (DiscoveryCheck).
  void watch_discovery();
  /// ros_discovery_info: one node per component; republished only when it changed.
  void publish_ros_discovery();
  /// ROS namespace of this container's nodes ("/drone_3").
  std::string node_namespace() const;
  void start_parameter_services();

  ContainerConfig cfg_;
  Clock clock_;
  Logger logger_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::unique_ptr<TopicCache> topics_;
  Blackboard blackboard_;
  DiscoveryHub discovery_;
  DiscoveryListener discovery_listener_{discovery_};  ///< feeds discovery_ from the participant
  std::unique_ptr<Executor> main_executor_;
  std::vector<std::unique_ptr<Executor>> dedicated_executors_;
  std::vector<std::unique_ptr<Component>> components_;
  std::vector<std::string> failures_;
  std::unique_ptr<ClockListener> clock_listener_;
  eprosima::fastdds::dds::DataReader* clock_reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* status_writer_ = nullptr;
  uint64_t status_timer_ = 0;
  StatusThrottle status_throttle_;  ///< status_heartbeat_s; used by the status timer only
  std::unique_ptr<RosDiscoveryPublisher> ros_discovery_;
  std::unique_ptr<RosoutPublisher> rosout_;
  std::unique_ptr<ParameterEventPublisher> parameter_events_;
  std::shared_ptr<NodeParameters> container_parameters_;  ///< the container node's own (log_level, use_sim_time)
  std::vector<std::unique_ptr<ParameterServer>> parameter_servers_;  ///< [0] = container node, then components
  uint64_t ros_discovery_timer_ = 0;
  RosDiscoveryLayout ros_discovery_layout_ = RosDiscoveryLayout::kJazzy;  ///< last one logged
  bool warned_mixed_layouts_ = false;
  DiscoveryCheck discovery_check_{0, 0.0};
  size_t discovery_max_known_ = 0;      ///< guarded by discovery_mu_
  double discovery_complete_at_s_ = -1; ///< [s] after start all peers were first known; guarded by discovery_mu_
  std::mutex discovery_mu_;  ///< guards discovery_check_ and discovery_stop_
  std::condition_variable discovery_cv_;
  bool discovery_stop_ = false;
  std::thread discovery_thread_;
  bool leader_ = false;
  bool started_ = false;
  bool shut_down_ = false;
};

}  // namespace swarmsight::runtime
