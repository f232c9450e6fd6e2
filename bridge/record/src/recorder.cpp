#include "swarmsight/bag/recorder.hpp"

#include <fnmatch.h>

#include <chrono>
#include <cstring>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include "swarmsight/msgs.hpp"
#include "swarmsight/runtime/raw_cdr_type.hpp"
#include "swarmsight/runtime/topics.hpp"

namespace swarmsight::bag {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;
using runtime::QosPreset;

namespace {

struct KnownType {
  std::string dds_name;  ///< swarmsight_msgs::msg::dds_::DroneState_
  uint32_t max_size = 0;
};

/// ROS type name -> DDS name and size, for every type of this build.
const std::map<std::string, KnownType>& known_types() {
  static const std::map<std::string, KnownType> m = [] {
    std::map<std::string, KnownType> out;
#define SWARMSIGHT_KNOWN_TYPE(T)                                             \
  {                                                                          \
    msgs::Traits<T>::PubSubType t;                                           \
    out[msgs::Traits<T>::ros_name()] = KnownType{t.getName(), t.m_typeSize}; \
  }
    SWARMSIGHT_FOR_EACH_MSG(SWARMSIGHT_KNOWN_TYPE)
#undef SWARMSIGHT_KNOWN_TYPE
    return out;
  }();
  return m;
}

/// "pkg::msg::dds_::Type_" -> "pkg/msg/Type" (rmw's mapping); "" if not a ROS type name.
std::string ros_type_of(const std::string& dds_name) {
  static const std::regex re(R"(^(\w+)::(msg|srv|action)::dds_::(\w+)_$)");
  std::smatch m;
  if (!std::regex_match(dds_name, m, re)) return "";
  return m[1].str() + "/" + m[2].str() + "/" + m[3].str();
}

struct FixedTopic {
  const char* type;  ///< ROS type
  QosPreset preset;
};

/// Topics whose type and QoS are known without discovery (subscribed at once,
/// so nothing from the start is lost).
std::optional<FixedTopic> fixed_topic(const std::string& name) {
  namespace t = runtime::topics;
  static const std::map<std::string, FixedTopic> fixed = {
      {t::kStates, {"swarmsight_msgs/msg/DroneState", QosPreset::kState}},
      {t::kDetections, {"swarmsight_msgs/msg/DetectionArray", QosPreset::kEvent}},
      {t::kObservationTasks, {"swarmsight_msgs/msg/ObservationTask", QosPreset::kCommand}},
      {t::kTaskStatus, {"swarmsight_msgs/msg/TaskStatus", QosPreset::kEvent}},
      {t::kDrift, {"swarmsight_msgs/msg/DriftEstimate", QosPreset::kReliableState}},
      {t::kLeader, {"swarmsight_msgs/msg/LeaderState", QosPreset::kReliableState}},
      {t::kFilterSnapshot, {"swarmsight_msgs/msg/FilterSnapshot", QosPreset::kSnapshot}},
      {t::kStatus, {"swarmsight_msgs/msg/ComponentStatus", QosPreset::kStatus}},
      {t::kClock, {"rosgraph_msgs/msg/Clock", QosPreset::kClock}},
      {t::kMarkers, {"visualization_msgs/msg/MarkerArray", QosPreset::kViz}},
  };
  if (auto it = fixed.find(name); it != fixed.end()) return it->second;
  static const std::regex odom(R"(^/drone_\d+/odometry$)"), vio(R"(^/drone_\d+/vio/odometry$)");
  if (std::regex_match(name, odom)) return FixedTopic{"nav_msgs/msg/Odometry", QosPreset::kViz};
  if (std::regex_match(name, vio)) return FixedTopic{"nav_msgs/msg/Odometry", QosPreset::kSensor};
  return std::nullopt;
}

bool is_glob(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

bool matches(const std::string& pattern, const std::string& name) {
  if (pattern == "*") return true;  // everything, across '/'
  return fnmatch(pattern.c_str(), name.c_str(), FNM_PATHNAME) == 0;
}

int64_t duration_ns(const eprosima::fastrtps::Duration_t& d) {
  if (d == eprosima::fastrtps::c_TimeInfinite) return -1;
  return static_cast<int64_t>(d.seconds) * 1000000000LL + d.nanosec;
}

QosProfile profile(dds::ReliabilityQosPolicyKind rel, dds::DurabilityQosPolicyKind dur,
                   const eprosima::fastrtps::Duration_t& deadline, const eprosima::fastrtps::Duration_t& lifespan,
                   dds::LivelinessQosPolicyKind live, const eprosima::fastrtps::Duration_t& lease) {
  QosProfile p;
  p.reliability = rel == dds::RELIABLE_RELIABILITY_QOS ? 1 : 2;
  p.durability = dur == dds::VOLATILE_DURABILITY_QOS ? 2 : 1;
  p.deadline_ns = duration_ns(deadline);
  p.lifespan_ns = duration_ns(lifespan);
  p.liveliness = live == dds::AUTOMATIC_LIVELINESS_QOS ? 1 : live == dds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS ? 2 : 3;
  p.liveliness_lease_duration_ns = duration_ns(lease);
  return p;
}

/// What a discovered writer offers (history is not announced: rosbag2 then
/// stores history 3 = unknown, depth 0).
QosProfile offer_of(const eprosima::fastrtps::WriterQos& q) {
  QosProfile p = profile(q.m_reliability.kind, q.m_durability.kind, q.m_deadline.period, q.m_lifespan.duration,
                         q.m_liveliness.kind, q.m_liveliness.lease_duration);
  p.history = 3;
  p.depth = 0;
  return p;
}

/// What our own preset writers offer (when no writer was discovered).
QosProfile offer_of(QosPreset preset) {
  const auto q = runtime::writer_qos(preset);
  QosProfile p = profile(q.reliability().kind, q.durability().kind, q.deadline().period, q.lifespan().duration,
                         q.liveliness().kind, q.liveliness().lease_duration);
  p.history = q.history().kind == dds::KEEP_LAST_HISTORY_QOS ? 1 : 2;
  p.depth = q.history().depth;
  return p;
}

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::vector<std::string> default_record_topics() {
  namespace t = runtime::topics;
  return {t::kStates, t::kDetections, t::kObservationTasks, t::kTaskStatus, t::kDrift, t::kLeader, "/drone_*/odometry"};
}

class Recorder::Impl : public dds::DomainParticipantListener {
 public:
  explicit Impl(RecorderOptions o) : opts_(std::move(o)), writer_(opts_.out, opts_.storage) {
    patterns_ = opts_.topics.empty() ? default_record_topics() : opts_.topics;
    for (uint32_t id : opts_.drones) patterns_.push_back("/" + runtime::drone_ns(id) + "/odometry");
    participant_ = runtime::create_participant(opts_.dds, "swarmsight_record",
                                               runtime::ParticipantIdentity{opts_.id, false, "tool"}, this);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (!subscriber_) throw std::runtime_error("record: cannot create a DDS subscriber");
    for (const auto& p : patterns_)
      if (!is_glob(p))
        if (const auto f = fixed_topic(p)) {
          const auto& k = known_types().at(f->type);
          subscribe(p, f->type, k.dds_name, k.max_size, runtime::reader_qos(f->preset), f->preset);
        }
  }

  ~Impl() override {
    try {
      stop();
    } catch (const std::exception&) {
    }
  }

  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    if (info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER) return;  // its offer stays on record
    std::lock_guard<std::mutex> l(disc_mu_);
    auto& d = discovered_[info.info.topicName().to_string()];
    d.dds_type = info.info.typeName().to_string();
    std::ostringstream guid;
    guid << info.info.guid();
    d.offers[guid.str()] = offer_of(info.info.m_qos);
    d.changed = true;
  }

  void poll() {
    std::map<std::string, Discovered> snapshot;
    {
      std::lock_guard<std::mutex> l(disc_mu_);
      for (auto& [name, d] : discovered_)
        if (d.changed) {
          snapshot[name] = d;
          d.changed = false;
        }
    }
    for (const auto& [dds_name, d] : snapshot) {
      if (dds_name.rfind("rt/", 0) != 0) continue;  // not a ROS topic (e.g. ros_discovery_info)
      const std::string ros_name = dds_name.substr(2);
      bool wanted = false;
      for (const auto& p : patterns_) wanted = wanted || matches(p, ros_name);
      if (!wanted) continue;
      if (!subs_.count(ros_name)) {
        std::string ros_type = ros_type_of(d.dds_type);
        if (ros_type.empty()) continue;
        uint32_t size = 4096;
        if (auto it = known_types().find(ros_type); it != known_types().end()) size = it->second.max_size;
        // rosbag2's rule: reliable only if every writer is, transient local only if every writer is.
        bool reliable = true, transient = true;
        for (const auto& [g, o] : d.offers)
          reliable = reliable && o.reliability == 1, transient = transient && o.durability == 1;
        dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
        q.reliability().kind = reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
        q.durability().kind = transient ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
        q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
        q.history().depth = 100;
        q.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
        subscribe(ros_name, ros_type, d.dds_type, size, q, std::nullopt);
      }
      auto& s = *subs_.at(ros_name);
      std::vector<QosProfile> offers;
      for (const auto& [g, o] : d.offers) offers.push_back(o);
      std::lock_guard<std::mutex> l(bag_mu_);
      if (!stopped_) writer_.set_offered_qos(s.topic_id, offered_qos_yaml(offers));
      s.offered = true;
    }
    std::lock_guard<std::mutex> l(bag_mu_);
    if (!stopped_) writer_.flush();
  }

  std::vector<std::pair<std::string, uint64_t>> counts() const {
    std::lock_guard<std::mutex> l(bag_mu_);
    std::vector<std::pair<std::string, uint64_t>> out;
    for (const auto& t : writer_.topics()) out.emplace_back(t.topic.name, t.message_count);
    return out;
  }
  uint64_t total() const {
    std::lock_guard<std::mutex> l(bag_mu_);
    return writer_.total();
  }

  BagMetadata stop() {
    if (participant_) {
      poll();  // the last offers
      for (auto& [name, s] : subs_) {
        s->reader->set_listener(nullptr);
        subscriber_->delete_datareader(s->reader);
        participant_->delete_topic(s->topic);
      }
      participant_->delete_subscriber(subscriber_);
      dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
      participant_ = nullptr;
    }
    std::lock_guard<std::mutex> l(bag_mu_);
    if (!stopped_) {
      for (auto& [name, s] : subs_)
        if (!s->offered && s->preset) writer_.set_offered_qos(s->topic_id, offered_qos_yaml({offer_of(*s->preset)}));
      stopped_ = true;
    }
    return writer_.close();
  }

  const std::string& dir() const { return writer_.dir(); }

 private:
  struct Sub : public dds::DataReaderListener {
    Impl* impl = nullptr;
    int topic_id = 0;
    dds::Topic* topic = nullptr;
    dds::DataReader* reader = nullptr;
    std::optional<QosPreset> preset;
    bool offered = false;
    void on_data_available(dds::DataReader* r) override {
      std::vector<uint8_t> buf;
      dds::SampleInfo si;
      while (r->take_next_sample(&buf, &si) == ReturnCode_t::RETCODE_OK)
        if (si.valid_data) impl->store(topic_id, buf);
    }
  };
  struct Discovered {
    std::string dds_type;
    std::map<std::string, QosProfile> offers;  // by writer GUID
    bool changed = false;
  };

  void subscribe(const std::string& ros_name, const std::string& ros_type, const std::string& dds_type,
                 uint32_t max_size, const dds::DataReaderQos& qos, std::optional<QosPreset> preset) {
    if (!registered_.count(dds_type)) {
      dds::TypeSupport ts(new runtime::RawCdrType(dds_type, max_size));
      if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("record: cannot register type " + dds_type);
      registered_.insert(dds_type);
    }
    auto s = std::make_unique<Sub>();
    s->impl = this;
    s->preset = preset;
    {
      std::lock_guard<std::mutex> l(bag_mu_);
      // A fixed topic starts with the offer of the project's preset (what our
      // writers offer); discovery replaces it with the writers' real offers.
      s->topic_id =
          writer_.add_topic(TopicInfo{ros_name, ros_type, "cdr", preset ? offered_qos_yaml({offer_of(*preset)}) : ""});
    }
    s->topic = participant_->create_topic(runtime::dds_topic_name(ros_name), dds_type, dds::TOPIC_QOS_DEFAULT);
    if (!s->topic) throw std::runtime_error("record: cannot create topic " + ros_name + " (" + dds_type + ")");
    s->reader = subscriber_->create_datareader(s->topic, qos, s.get(), dds::StatusMask::data_available());
    if (!s->reader) throw std::runtime_error("record: cannot subscribe to " + ros_name);
    subs_[ros_name] = std::move(s);
  }

  void store(int topic_id, const std::vector<uint8_t>& bytes) {
    const int64_t t = now_ns();
    std::lock_guard<std::mutex> l(bag_mu_);
    if (!stopped_) writer_.write(topic_id, t, bytes.data(), bytes.size());
  }

  RecorderOptions opts_;
  std::vector<std::string> patterns_;
  mutable std::mutex bag_mu_;  // writer_ and stopped_: listeners run on Fast DDS threads
  BagWriter writer_;
  bool stopped_ = false;
  dds::DomainParticipant* participant_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::set<std::string> registered_;
  std::map<std::string, std::unique_ptr<Sub>> subs_;  // by ROS name; touched by the caller's thread only
  std::mutex disc_mu_;
  std::map<std::string, Discovered> discovered_;  // by DDS topic name
};

namespace {
// Bad options fail before the bag folder is created.
RecorderOptions checked(RecorderOptions o) {
  if (o.storage != kStorageMcap && o.storage != kStorageSqlite3)
    throw params::ParamError("record: storage '" + o.storage + "' is not one of mcap, sqlite3");
  for (const auto& p : o.topics)
    if (p != "*" && (p.empty() || p[0] != '/'))
      throw params::ParamError("record: topic '" + p + "' must be a ROS name starting with '/' (or '*')");
  (void)runtime::security_properties(o.dds.security, o.id);  // missing credential files, named
  return o;
}
}  // namespace

Recorder::Recorder(RecorderOptions opts) : impl_(std::make_unique<Impl>(checked(std::move(opts)))) {}
Recorder::~Recorder() = default;
void Recorder::poll() { impl_->poll(); }
std::vector<std::pair<std::string, uint64_t>> Recorder::counts() const { return impl_->counts(); }
uint64_t Recorder::total() const { return impl_->total(); }
BagMetadata Recorder::stop() { return impl_->stop(); }
const std::string& Recorder::dir() const { return impl_->dir(); }

}  // namespace swarmsight::bag
