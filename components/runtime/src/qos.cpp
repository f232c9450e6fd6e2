#include "swarmsight/runtime/qos.hpp"

#include <algorithm>
#include <stdexcept>

namespace swarmsight::runtime {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

namespace {
Duration_t seconds(double s) {
  const auto sec = static_cast<int32_t>(s);
  return Duration_t(sec, static_cast<uint32_t>((s - sec) * 1e9));
}

struct Shape {
  bool reliable;
  bool transient_local;
  int depth;
  double lifespan_s;  // 0 = infinite
};

Shape shape_of(QosPreset p, const QosTuning& t, bool reader) {
  switch (p) {
    case QosPreset::kSensor: return {false, false, 5, 0.0};
    case QosPreset::kState: return {false, false, reader ? t.state_reader_depth : 1, t.state_lifespan_s};
    case QosPreset::kReliableState: return {true, true, 1, 0.0};
    case QosPreset::kSnapshot: return {true, true, 1, 0.0};
    case QosPreset::kCommand: return {true, false, 20, t.command_lifespan_s};
    case QosPreset::kEvent: return {true, false, t.event_depth, 0.0};
    case QosPreset::kViz: return {true, false, 10, 0.0};
    case QosPreset::kClock: return {false, false, 1, 0.0};
    case QosPreset::kStatus:
      return {false, false, reader ? t.status_reader_depth : 10, 0.0};
    case QosPreset::kTf: return {true, false, 100, 0.0};
    case QosPreset::kTfStatic: return {true, true, reader ? 100 : 1, 0.0};
    case QosPreset::kRosout: return {true, true, 1000, 10.0};
    case QosPreset::kParameterEvents: return {true, false, 1000, 0.0};
    case QosPreset::kService: return {true, false, 10, 0.0};
  }
  throw std::logic_error("unhandled QoS preset");
}

template <class Q>
void apply_common(Q& q, const Shape& s) {
  q.reliability().kind = s.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = s.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = s.depth;
  // Fast DDS caps a KEEP_LAST depth at resource_limits().max_samples_per_instance
  // (400 by default) with only a log warning, so the deep histories (status
  // readers 1024, rosout and parameter_events 1000) raise the limit themselves.
  auto& limits = q.resource_limits();
  if (limits.max_samples_per_instance > 0 && s.depth > limits.max_samples_per_instance) {
    limits.max_samples_per_instance = s.depth;
    if (limits.max_samples > 0) limits.max_samples = std::max(limits.max_samples, limits.max_instances * s.depth);
  }
  if (s.lifespan_s > 0.0) q.lifespan().duration = seconds(s.lifespan_s);
  // Variable-size types (images, snapshots, marker arrays): grow buffers on demand.
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}
}  // namespace

const char* to_string(QosPreset p) {
  switch (p) {
    case QosPreset::kSensor: return "sensor";
    case QosPreset::kState: return "state";
    case QosPreset::kReliableState: return "reliable_state";
    case QosPreset::kSnapshot: return "snapshot";
    case QosPreset::kCommand: return "command";
    case QosPreset::kEvent: return "event";
    case QosPreset::kViz: return "viz";
    case QosPreset::kClock: return "clock";
    case QosPreset::kStatus: return "status";
    case QosPreset::kTf: return "tf";
    case QosPreset::kTfStatic: return "tf_static";
    case QosPreset::kRosout: return "rosout";
    case QosPreset::kParameterEvents: return "parameter_events";
    case QosPreset::kService: return "service";
  }
  return "?";
}

std::vector<QosPreset> all_presets() {
  return {QosPreset::kSensor, QosPreset::kState,  QosPreset::kReliableState,
          QosPreset::kSnapshot, QosPreset::kCommand, QosPreset::kEvent,
          QosPreset::kViz,    QosPreset::kClock,  QosPreset::kStatus,
          QosPreset::kTf,     QosPreset::kTfStatic, QosPreset::kRosout, QosPreset::kParameterEvents,
          QosPreset::kService};
}

QosPreset preset_from_string(const std::string& name) {
  std::string names;
  for (auto p : all_presets()) {
    if (name == to_string(p)) return p;
    names += (names.empty() ? "" : ", ") + std::string(to_string(p));
  }
  throw std::invalid_argument("unknown QoS preset '" + name + "' (known: " + names + ")");
}

dds::DataWriterQos writer_qos(QosPreset p, const QosTuning& t) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  const Shape s = shape_of(p, t, false);
  apply_common(q, s);
  if (s.reliable) {
    q.reliable_writer_qos().times.heartbeatPeriod = seconds(t.heartbeat_period_s);
    q.reliable_writer_qos().times.nackResponseDelay = seconds(t.nack_response_delay_s);
  }
  if (p == QosPreset::kSnapshot) {
    q.publish_mode().kind = dds::ASYNCHRONOUS_PUBLISH_MODE;
    q.publish_mode().flow_controller_name = kSnapshotFlowController;
  }
  return q;
}

dds::DataReaderQos reader_qos(QosPreset p, const QosTuning& t) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  apply_common(q, shape_of(p, t, true));
  return q;
}

std::string type_hash_user_data(const char* rihs01) {
  if (!rihs01 || !*rihs01) return "";
  return "typehash=" + std::string(rihs01) + ";";
}

namespace {
std::vector<eprosima::fastrtps::rtps::octet> user_data_bytes(const char* rihs01) {
  const std::string s = type_hash_user_data(rihs01);
  return {s.begin(), s.end()};
}
}  // namespace

void announce_type_hash(dds::DataWriterQos& q, const char* rihs01) { q.user_data().data_vec(user_data_bytes(rihs01)); }
void announce_type_hash(dds::DataReaderQos& q, const char* rihs01) { q.user_data().data_vec(user_data_bytes(rihs01)); }

}  // namespace swarmsight::runtime
