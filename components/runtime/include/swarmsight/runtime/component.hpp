#pragma once
// The component API, modelled on rclcpp_components and Drake's declared ports.
//
// A component is a class deriving from Component, built as a shared library
// with swarmsight_add_component() and registered with
// SWARMSIGHT_REGISTER_COMPONENT(Class, "name"). Its constructor declares every
// port (publisher/subscription with topic and QoS preset) and timer, and loads
// its parameters; after construction the container starts the executors.
//
//   class Heartbeat : public runtime::Component {
//    public:
//     explicit Heartbeat(runtime::ComponentContext ctx) : Component(std::move(ctx)) {
//       params_ = load_params<HeartbeatParams>();
//       out_ = create_publisher<swarmsight_msgs::msg::DroneState>(topics::kStates, QosPreset::kState);
//       create_timer(1.0 / params_.rate_hz, [this] { tick(); });
//     }
//   };
//   SWARMSIGHT_REGISTER_COMPONENT(Heartbeat, "heartbeat")
//
// Callbacks of one component run one at a time on its executor: no locking
// needed inside a component. Bad input in a callback is dropped with drop(),
// never thrown (an exception escaping a callback is caught, logged and counted
// as "callback_exception", but that is a bug).
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <yaml-cpp/yaml.h>

#include "swarmsight/common/params.hpp"
#include "swarmsight/msgs.hpp"
#include "swarmsight/runtime/blackboard.hpp"
#include "swarmsight/runtime/discovery.hpp"
#include "swarmsight/runtime/clock.hpp"
#include "swarmsight/runtime/drop_counter.hpp"
#include "swarmsight/runtime/executor.hpp"
#include "swarmsight/runtime/logging.hpp"
#include "swarmsight/runtime/parameters.hpp"
#include "swarmsight/runtime/qos.hpp"
#include "swarmsight/runtime/topics.hpp"

namespace swarmsight::runtime {

/// Shared per participant: DDS allows one Topic object per name, and every
/// component of a container may use the same topic.
class TopicCache {
 public:
  explicit TopicCache(eprosima::fastdds::dds::DomainParticipant* p) : participant_(p) {}
  ~TopicCache();
  /// Registers the type if needed and returns the topic; throws
  /// std::runtime_error if the name is already used with another type.
  eprosima::fastdds::dds::Topic* get(const std::string& dds_name, eprosima::fastdds::dds::TypeSupport type);
  eprosima::fastdds::dds::DomainParticipant* participant() const { return participant_; }

 private:
  eprosima::fastdds::dds::DomainParticipant* participant_;
  std::mutex mu_;
  std::vector<eprosima::fastdds::dds::Topic*> topics_;
};

/// What the container hands a component.
struct ComponentContext {
  std::string type_name;      ///< registered name, e.g. "drift_estimator"
  std::string instance_name;  ///< unique in the container (defaults to type_name)
  uint32_t drone_id = 0;
  eprosima::fastdds::dds::DomainParticipant* participant = nullptr;
  eprosima::fastdds::dds::Publisher* publisher = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber = nullptr;
  TopicCache* topics = nullptr;
  Clock* clock = nullptr;
  Executor* executor = nullptr;
  QosTuning qos;
  YAML::Node params;          ///< this component's `params:` map (may be null)
  std::string params_owner;   ///< "component 'x' (config/file.yaml)" for error messages
  Logger logger;
  /// Hands leadership to the container (leader election calls it): activates
  /// or deactivates every leader-only component of this container.
  std::function<void(bool leader, uint64_t term)> set_leader;
  /// Participant identity announced in USER_DATA (election reads peers' copies).
  bool can_lead = true;
  /// ContainerSettings::bind_senders (see Component::sent_by_drone).
  bool bind_senders = false;
  /// Objects shared with the other components of this container (see blackboard.hpp).
  Blackboard* blackboard = nullptr;
  /// Participant discovery events of this container's participant.
  DiscoveryHub* discovery = nullptr;
  /// ROS-style topic remapping from the container's `remap:` section, "~"
  /// already expanded on both sides: "/drone_3/vio/odometry" -> "/mavros/odometry/out".
  std::map<std::string, std::string> remap;
};

/// One declared port, for introspection (`swarmsight container --list-ports`) and docs.
struct PortInfo {
  enum class Direction { kIn, kOut };
  Direction direction;
  std::string ros_topic;
  std::string ros_type;
  QosPreset qos;
};

/// An object shared with the other components of this container through the
/// blackboard (blackboard.hpp), for introspection and docs like a port.
struct SharedInfo {
  PortInfo::Direction direction;  ///< kOut: this component shares it; kIn: it uses it
  std::string name;               ///< blackboard name, e.g. "drift_estimator.filter"
  std::string type;               ///< C++ type, e.g. "estimation::SharedDriftFilter"
};

/// Metadata of a received sample.
struct MessageInfo {
  double source_time = 0.0;  ///< writer's source timestamp [s] (system time)
  bool from_self = false;    ///< written by this container's participant
  /// The writer's participant (compare with PeerEvent::guid_prefix via sender_text()).
  eprosima::fastrtps::rtps::GuidPrefix_t sender;
  /// The sender's GUID prefix in PeerEvent::guid_prefix's text form.
  std::string sender_text() const;
};

class Component;

/// A typed output port.
template <class Msg>
class Publisher {
 public:
  Publisher(eprosima::fastdds::dds::DataWriter* w, std::string topic) : writer_(w), topic_(std::move(topic)) {}
  /// Publishes; returns false (and counts) if DDS refused the sample.
  bool publish(const Msg& m) {
    if (writer_->write(const_cast<Msg*>(&m))) {
      ++published_;
      return true;
    }
    ++failed_;
    return false;
  }
  uint64_t published() const { return published_; }
  uint64_t failed() const { return failed_; }
  const std::string& topic() const { return topic_; }
  /// Number of matched readers (for start-up waits in tests and tools).
  size_t matched() const {
    // get_matched_subscriptions() is unsupported in Fast DDS 2.9; the status is.
    eprosima::fastdds::dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return static_cast<size_t>(st.current_count);
  }
  eprosima::fastdds::dds::DataWriter* writer() const { return writer_; }

 private:
  eprosima::fastdds::dds::DataWriter* writer_;
  std::string topic_;
  std::atomic<uint64_t> published_{0};
  std::atomic<uint64_t> failed_{0};
};

/// Base of the typed subscriptions: Fast DDS listener threads only post a
/// "drain" job; samples are taken and handed to the callback on the executor.
class SubscriptionBase : public eprosima::fastdds::dds::DataReaderListener,
                         public std::enable_shared_from_this<SubscriptionBase> {
 public:
  SubscriptionBase(Executor* ex, eprosima::fastrtps::rtps::GuidPrefix_t self) : executor_(ex), self_(self) {}
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  virtual void drain() = 0;
  void set_reader(eprosima::fastdds::dds::DataReader* r) { reader_ = r; }
  eprosima::fastdds::dds::DataReader* reader() const { return reader_.load(); }
  uint64_t received() const { return received_; }
  /// Detach from the executor: later posts become no-ops (shutdown).
  void close() { closed_ = true; }

 protected:
  MessageInfo make_info(const eprosima::fastdds::dds::SampleInfo& si) const;
  Executor* executor_;
  eprosima::fastrtps::rtps::GuidPrefix_t self_;
  std::atomic<eprosima::fastdds::dds::DataReader*> reader_{nullptr};
  std::atomic<bool> pending_{false};
  std::atomic<bool> closed_{false};
  std::atomic<uint64_t> received_{0};
};

template <class Msg>
class Subscription : public SubscriptionBase {
 public:
  using Callback = std::function<void(const Msg&, const MessageInfo&)>;
  Subscription(Executor* ex, eprosima::fastrtps::rtps::GuidPrefix_t self, Callback cb)
      : SubscriptionBase(ex, self), cb_(std::move(cb)) {}
  void drain() override {
    pending_ = false;
    auto* reader = reader_.load();
    if (closed_ || !reader) return;
    Msg msg;
    eprosima::fastdds::dds::SampleInfo si;
    while (!closed_ && reader->take_next_sample(&msg, &si) == ReturnCode_t::RETCODE_OK) {
      if (!si.valid_data) continue;
      ++received_;
      cb_(msg, make_info(si));
    }
  }

 private:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  Callback cb_;
};

class Component {
 public:
  explicit Component(ComponentContext ctx);
  virtual ~Component();
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  /// Leader-only components (filter, planner) return true: the container (via
  /// leader election) calls set_active(true) on exactly one drone.
  virtual bool leader_only() const { return false; }
  /// Called on the component's executor when it becomes active / inactive.
  virtual void on_activate() {}
  virtual void on_deactivate() {}
  /// Runs on_activate/on_deactivate on the executor (thread-safe).
  void set_active(bool active, uint64_t term = 0);
  bool active() const { return active_; }
  /// Leader term given with the last activation (0 = not from an election).
  uint64_t leader_term() const { return leader_term_; }

  /// Called once before the executors stop (publish final reports here).
  virtual void on_shutdown() {}

  const std::string& name() const { return ctx_.instance_name; }
  const std::string& type_name() const { return ctx_.type_name; }
  const std::vector<PortInfo>& ports() const { return ports_; }
  const std::vector<SharedInfo>& shared_objects() const { return shared_; }
  const DropCounters& drops() const { return drops_; }
  Logger& log() { return ctx_.logger; }
  uint32_t drone_id() const { return ctx_.drone_id; }
  /// True if the message may speak for drone `id`: always unless the
  /// container binds senders; then only if this container wrote it as drone
  /// `id`, or its participant announces role "drone" and drone id `id` in
  /// USER_DATA (docs/security.md, "A malicious peer with valid credentials").
  bool sent_by_drone(const MessageInfo& info, uint32_t id) const;
  /// Extra counters a component reports besides drops (published on /swarm/status).
  virtual std::vector<std::pair<std::string, uint64_t>> counters() const { return {}; }
  /// One line of what the component saw (printed at shutdown, on /swarm/status).
  virtual std::string summary() const { return ""; }

  /// Detaches every subscription (called by the container before teardown).
  void close_ports();
  /// The ROS name a port really uses: "~" expanded, then the container's remap applied.
  std::string resolve_topic(const std::string& ros_topic) const;
  /// GUIDs of this component's readers / writers (ros_discovery_info lists them per node).
  /// Ports are created in the constructor, so this is stable once the component is loaded.
  std::vector<eprosima::fastrtps::rtps::GUID_t> reader_guids() const;
  std::vector<eprosima::fastrtps::rtps::GUID_t> writer_guids() const;
  /// How many endpoints each port has matched, as this participant's
  /// discovery sees it: "matched_readers:<topic>" per writer and
  /// "matched_writers:<topic>" per reader. Published on /swarm/status with the
  /// counters, so a supervisor (world_sim's start gate, an operator) can tell
  /// a swarm that is up from one whose discovery is still incomplete: over a
  /// lossy link one side of a pair can match long before the other.
  std::vector<std::pair<std::string, uint64_t>> matched_counts() const;
  const ComponentContext& context() const { return ctx_; }
  /// This node's ROS 2 parameters: every field of the structs loaded with load_params, plus
  /// log_level and use_sim_time (served by the container's ParameterServer).
  const std::shared_ptr<NodeParameters>& parameters() const { return parameters_; }

 protected:
  template <class Msg>
  std::shared_ptr<Publisher<Msg>> create_publisher(const std::string& ros_topic, QosPreset preset);

  template <class Msg>
  std::shared_ptr<Subscription<Msg>> create_subscription(
      const std::string& ros_topic, QosPreset preset,
      typename Subscription<Msg>::Callback cb);

  /// A periodic timer on the component clock and executor; returns its id.
  uint64_t create_timer(double period_s, std::function<void()> cb);
  void cancel_timer(uint64_t id);

  /// Loads and validates this component's parameters (throws params::ParamError) and
  /// makes every field a (read-only) ROS 2 parameter of this node.
  template <class P>
  P load_params() {
    P p = params::load<P>(ctx_.params, ctx_.params_owner);
    parameters_->add(std::make_shared<StructParameters<P>>(p, ctx_.params_owner));
    return p;
  }

  /// Lets `names` of the struct P (loaded before with load_params<P>) change at run time
  /// (`ros2 param set`). A change is validated as loading validates (field rules and P's
  /// check()); once accepted, `on_change` gets the whole new struct on this component's
  /// executor, between two callbacks. Only for fields nothing was derived from at load.
  template <class P>
  void allow_runtime_change(std::set<std::string> names, std::function<void(const P&)> on_change) {
    auto s = parameters_->find<StructParameters<P>>();
    if (!s) throw std::logic_error("allow_runtime_change<P>() before load_params<P>()");
    Executor* ex = ctx_.executor;
    s->allow_runtime_change(std::move(names), [ex, cb = std::move(on_change)](const P& p) {
      ex->post([cb, p] { cb(p); });
    });
  }

  /// Shares `obj` on the container's blackboard under `name` and records it
  /// (listed by --list-ports); `type` names the C++ type for people.
  template <class T>
  void share(const std::string& name, std::shared_ptr<T> obj, const std::string& type) {
    blackboard().put(name, std::move(obj));
    shared_.push_back({PortInfo::Direction::kOut, name, type});
  }
  /// Declares (in the constructor) that this component uses the blackboard
  /// object `name`, which it may look up later with blackboard().get<T>().
  void uses_shared(const std::string& name, const std::string& type) {
    shared_.push_back({PortInfo::Direction::kIn, name, type});
  }

  /// Counts a dropped input by reason and logs it, rate-limited per reason.
  void drop(const std::string& reason, const std::string& detail = "");

  Clock& clock() { return *ctx_.clock; }
  double now() const { return ctx_.clock->now(); }
  Executor& executor() { return *ctx_.executor; }
  Blackboard& blackboard() { return *ctx_.blackboard; }
  DiscoveryHub& discovery() { return *ctx_.discovery; }

 private:
  eprosima::fastdds::dds::DataWriter* make_writer(const std::string& ros_topic, QosPreset preset,
                                                  eprosima::fastdds::dds::TypeSupport type,
                                                  const std::string& ros_type);
  eprosima::fastdds::dds::DataReader* make_reader(const std::string& ros_topic, QosPreset preset,
                                                  eprosima::fastdds::dds::TypeSupport type,
                                                  const std::string& ros_type,
                                                  std::shared_ptr<SubscriptionBase> listener);
  eprosima::fastrtps::rtps::GuidPrefix_t self_prefix() const;

  ComponentContext ctx_;
  std::vector<PortInfo> ports_;
  std::vector<SharedInfo> shared_;
  std::vector<eprosima::fastdds::dds::DataWriter*> writers_;
  std::vector<std::string> writer_topics_, reader_topics_;  ///< resolved ROS names, parallel to writers_ / readers_
  std::vector<std::pair<eprosima::fastdds::dds::DataReader*, std::shared_ptr<SubscriptionBase>>> readers_;
  std::vector<uint64_t> timers_;
  DropCounters drops_;
  RateLimiter drop_log_limiter_;
  std::atomic<bool> active_{false};
  std::atomic<uint64_t> leader_term_{0};
  std::shared_ptr<NodeParameters> parameters_;
};

template <class Msg>
std::shared_ptr<Publisher<Msg>> Component::create_publisher(const std::string& ros_topic, QosPreset preset) {
  using Traits = msgs::Traits<Msg>;
  eprosima::fastdds::dds::TypeSupport type(new typename Traits::PubSubType());
  const std::string topic = resolve_topic(ros_topic);
  auto* w = make_writer(topic, preset, type, Traits::ros_name());
  return std::make_shared<Publisher<Msg>>(w, topic);
}

template <class Msg>
std::shared_ptr<Subscription<Msg>> Component::create_subscription(const std::string& ros_topic, QosPreset preset,
                                                                  typename Subscription<Msg>::Callback cb) {
  using Traits = msgs::Traits<Msg>;
  eprosima::fastdds::dds::TypeSupport type(new typename Traits::PubSubType());
  const std::string topic = resolve_topic(ros_topic);
  auto sub = std::make_shared<Subscription<Msg>>(ctx_.executor, self_prefix(), std::move(cb));
  auto* r = make_reader(topic, preset, type, Traits::ros_name(), sub);
  sub->set_reader(r);
  return sub;
}

}  // namespace swarmsight::runtime
