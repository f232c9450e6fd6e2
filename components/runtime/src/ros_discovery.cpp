#include "swarmsight/runtime/ros_discovery.hpp"

#include <algorithm>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "guid_bytes.hpp"
#include "swarmsight/runtime/component.hpp"

namespace swarmsight::runtime {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;
using eprosima::fastdds::dds::DataReaderListener;

rmw_dds_common::msg::Gid to_gid(const rtps::GUID_t& guid) {
  rmw_dds_common::msg::Gid g;
  auto& d = g.data();  // 16 bytes of GUID, zero padded to the layout's size
  d.fill(0);
  const EndpointGuid bytes = to_endpoint_guid(guid);
  std::copy(bytes.begin(), bytes.end(), d.begin());
  return g;
}

rtps::GUID_t from_gid(const rmw_dds_common::msg::Gid& gid) {
  EndpointGuid bytes{};
  std::copy_n(gid.data().begin(), bytes.size(), bytes.begin());
  return to_rtps_guid(bytes);
}

RosDiscoveryLayout ros_discovery_layout_from_string(const std::string& s) {
  if (s == "jazzy" || s == "iron") return RosDiscoveryLayout::kJazzy;
  if (s == "humble") return RosDiscoveryLayout::kHumble;
  throw std::invalid_argument("ros_discovery_info layout '" + s + "': one of {auto, jazzy, iron, humble}");
}

const char* to_string(RosDiscoveryLayout l) { return l == RosDiscoveryLayout::kHumble ? "humble" : "jazzy"; }

namespace {
/// A CDR reader over a payload (after the encapsulation header), alignment
/// relative to its start as CDR defines it.
class CdrScan {
 public:
  CdrScan(const uint8_t* d, size_t n, bool little) : d_(d), n_(n), little_(little) {}
  bool u32(uint32_t& v) {
    pos_ = (pos_ + 3) & ~size_t{3};
    if (pos_ + 4 > n_) return false;
    const uint8_t* b = d_ + pos_;
    v = little_ ? (uint32_t{b[0]} | uint32_t{b[1]} << 8 | uint32_t{b[2]} << 16 | uint32_t{b[3]} << 24)
                : (uint32_t{b[3]} | uint32_t{b[2]} << 8 | uint32_t{b[1]} << 16 | uint32_t{b[0]} << 24);
    pos_ += 4;
    return true;
  }
  bool skip(size_t k) {
    if (k > n_ - pos_) return false;
    pos_ += k;
    return true;
  }
  /// A string<256>: length incl. the NUL, 1..257, NUL last.
  bool str() {
    uint32_t len = 0;
    if (!u32(len) || len < 1 || len > 257 || len > n_ - pos_ || d_[pos_ + len - 1] != 0) return false;
    pos_ += len;
    return true;
  }
  size_t left() const { return n_ - pos_; }
  bool zeros_left() const {
    for (size_t i = pos_; i < n_; ++i)
      if (d_[i] != 0) return false;
    return true;
  }

 private:
  const uint8_t* d_;
  size_t n_;
  bool little_;
  size_t pos_ = 0;
};

bool parses_with_gid_size(const uint8_t* d, size_t n, bool little, size_t gid) {
  CdrScan c(d, n, little);
  uint32_t nodes = 0;
  if (!c.skip(gid) || !c.u32(nodes) || nodes > 100000) return false;
  for (uint32_t i = 0; i < nodes; ++i) {
    if (!c.str() || !c.str()) return false;
    for (int k = 0; k < 2; ++k) {
      uint32_t g = 0;
      if (!c.u32(g) || g > (n / gid) || !c.skip(size_t{g} * gid)) return false;
    }
  }
  return c.left() <= 3 && c.zeros_left();
}
}  // namespace

std::optional<RosDiscoveryLayout> detect_gid_layout(const uint8_t* data, size_t size) {
  if (size < 4 || data[0] != 0) return std::nullopt;
  // Encapsulation: 0x0000 CDR big endian, 0x0001 CDR little endian (XCDR1, what both RMWs write).
  if (data[1] > 1) return std::nullopt;
  const bool little = data[1] == 1;
  const bool jazzy = parses_with_gid_size(data + 4, size - 4, little, 16);
  const bool humble = parses_with_gid_size(data + 4, size - 4, little, 24);
  if (jazzy == humble) return std::nullopt;
  return jazzy ? RosDiscoveryLayout::kJazzy : RosDiscoveryLayout::kHumble;
}

/// Serialized bytes (with the encapsulation header) as a DDS type: the writer
/// sends either layout's bytes, the reader gets any participant's bytes as they
/// are, both under ROS 2's one type name.
struct RawCdr {
  std::vector<uint8_t> bytes;
};

class RawCdrType : public dds::TopicDataType {
 public:
  RawCdrType() {
    setName(kRosDiscoveryType);
    m_typeSize = 64 * 1024;  // a preallocation hint; payloads grow (PREALLOCATED_WITH_REALLOC)
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    const auto& b = static_cast<RawCdr*>(data)->bytes;
    if (b.size() < 4 || b.size() > payload->max_size) return false;
    std::memcpy(payload->data, b.data(), b.size());
    payload->length = static_cast<uint32_t>(b.size());
    payload->encapsulation = b[1] == 1 ? CDR_LE : CDR_BE;
    return true;
  }
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    auto& b = static_cast<RawCdr*>(data)->bytes;
    b.assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<uint32_t>(static_cast<RawCdr*>(data)->bytes.size()); };
  }
  void* createData() override { return new RawCdr(); }
  void deleteData(void* data) override { delete static_cast<RawCdr*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }
};

template <class Msg, class PubSub>
RawCdr serialize_raw(const Msg& m) {
  PubSub ts;
  rtps::SerializedPayload_t payload(ts.getSerializedSizeProvider(const_cast<Msg*>(&m))());
  RawCdr raw;
  if (!ts.serialize(const_cast<Msg*>(&m), &payload)) return raw;
  raw.bytes.assign(payload.data, payload.data + payload.length);
  return raw;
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

class RosDiscoveryPublisher::Listener : public dds::DataReaderListener {
 public:
  explicit Listener(RosDiscoveryPublisher& owner) : owner_(owner) {}
  void on_data_available(dds::DataReader* r) override {
    RawCdr raw;
    dds::SampleInfo si;
    while (r->take_next_sample(&raw, &si) == ReturnCode_t::RETCODE_OK) {
      if (!si.valid_data) continue;
      if (const auto l = detect_gid_layout(raw.bytes.data(), raw.bytes.size()))
        owner_.on_remote(prefix_text(si.sample_identity.writer_guid().guidPrefix), *l);
    }
  }

 private:
  RosDiscoveryPublisher& owner_;
};

RosDiscoveryPublisher::RosDiscoveryPublisher(dds::Publisher* pub, RosDiscoveryLayout layout, bool automatic,
                                             std::function<bool(const std::string&)> is_own_kind)
    : pub_(pub), layout_(layout), automatic_(automatic), is_own_kind_(std::move(is_own_kind)) {
  auto* participant = const_cast<dds::DomainParticipant*>(pub_->get_participant());
  dds::TypeSupport type(new RawCdrType());
  if (participant->register_type(type, kRosDiscoveryType) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error(std::string("cannot register ") + kRosDiscoveryType);
  topic_ = participant->create_topic(kRosDiscoveryTopic, kRosDiscoveryType, dds::TOPIC_QOS_DEFAULT);
  if (!topic_) throw std::runtime_error("cannot create the ros_discovery_info topic");
  auto wq = ros_discovery_writer_qos();
  wq.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  // Iron and later announce the type hash (of the 16-byte-Gid type, the jazzy
  // layout); Humble has none and ignores it.
  if (layout_ != RosDiscoveryLayout::kHumble)
    announce_type_hash(wq, msgs::Traits<rmw_dds_common::msg::ParticipantEntitiesInfo>::type_hash());
  writer_ = pub_->create_datawriter(topic_, wq);
  if (!writer_) throw std::runtime_error("cannot create the ros_discovery_info writer");
  if (automatic_) {
    sub_ = participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    listener_ = std::make_unique<Listener>(*this);
    auto rq = ros_discovery_reader_qos();
    // Every participant's latest message (keyless topic: one history for all writers).
    rq.history().depth = 100;
    rq.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    if (sub_) reader_ = sub_->create_datareader(topic_, rq, listener_.get(), dds::StatusMask::data_available());
    if (!reader_) throw std::runtime_error("cannot create the ros_discovery_info reader (layout auto)");
  }
}

RosDiscoveryPublisher::~RosDiscoveryPublisher() {
  if (reader_) {
    reader_->set_listener(nullptr);
    sub_->delete_datareader(reader_);
  }
  auto* participant = const_cast<dds::DomainParticipant*>(pub_->get_participant());
  if (sub_) participant->delete_subscriber(sub_);
  if (writer_) pub_->delete_datawriter(writer_);
  if (topic_) participant->delete_topic(topic_);
}

void RosDiscoveryPublisher::on_remote(const std::string& prefix, RosDiscoveryLayout l) {
  if (prefix == prefix_text(pub_->get_participant()->guid().guidPrefix) || (is_own_kind_ && is_own_kind_(prefix)))
    return;
  std::lock_guard<std::mutex> lock(mu_);
  const bool first = seen_.empty();
  seen_[prefix] = l;
  if (first) {
    layout_ = l;  // the first ROS 2 participant decides
    return;
  }
  if (l != layout_.load()) mixed_ = true;
}

std::map<std::string, RosDiscoveryLayout> RosDiscoveryPublisher::ros_participants() const {
  std::lock_guard<std::mutex> lock(mu_);
  return seen_;
}

bool RosDiscoveryPublisher::update(const rmw_dds_common::msg::ParticipantEntitiesInfo& info) {
  const RosDiscoveryLayout layout = layout_.load();
  if (have_last_ && info == last_ && layout == last_layout_) return false;
  RawCdr raw = layout == RosDiscoveryLayout::kHumble
                   ? serialize_raw<rmw_dds_common_humble::msg::ParticipantEntitiesInfo,
                                   rmw_dds_common_humble::msg::ParticipantEntitiesInfoPubSubType>(to_humble(info))
                   : serialize_raw<rmw_dds_common::msg::ParticipantEntitiesInfo,
                                   rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType>(info);
  if (raw.bytes.empty() || !writer_->write(&raw)) return false;
  last_ = info;
  last_layout_ = layout;
  have_last_ = true;
  ++published_;
  return true;
}

}  // namespace swarmsight::runtime
