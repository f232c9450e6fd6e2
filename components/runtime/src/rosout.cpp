#include "swarmsight/runtime/rosout.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include <spdlog/sinks/base_sink.h>

namespace swarmsight::runtime {

namespace dds = eprosima::fastdds::dds;

std::string ros_logger_name(const std::string& node_namespace, const std::string& node_name) {
  std::string ns = node_namespace;
  while (!ns.empty() && ns.front() == '/') ns.erase(ns.begin());
  std::replace(ns.begin(), ns.end(), '/', '.');
  return ns.empty() ? node_name : ns + "." + node_name;
}

uint8_t rosout_level(spdlog::level::level_enum l) {
  switch (l) {
    case spdlog::level::trace:
    case spdlog::level::debug: return 10;
    case spdlog::level::info: return 20;
    case spdlog::level::warn: return 30;
    case spdlog::level::err: return 40;
    case spdlog::level::critical: return 50;
    default: return 20;
  }
}

struct RosoutPublisher::Channel {
  std::mutex mu;
  dds::DataWriter* writer = nullptr;  // null once detached
  uint64_t published = 0;

  void write(rcl_interfaces::msg::Log& m) {
    std::lock_guard<std::mutex> l(mu);
    if (writer && writer->write(&m)) ++published;
  }
};

namespace {
class RosoutSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  RosoutSink(std::shared_ptr<RosoutPublisher::Channel> ch, std::string name) : ch_(std::move(ch)), name_(std::move(name)) {}

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    rcl_interfaces::msg::Log m;
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(msg.time.time_since_epoch()).count();
    m.stamp().sec(static_cast<int32_t>(ns / 1000000000));
    m.stamp().nanosec(static_cast<uint32_t>(ns % 1000000000));
    m.level(rosout_level(msg.level));
    m.name(name_);
    m.msg(std::string(msg.payload.data(), msg.payload.size()));
    if (msg.source.filename) m.file(msg.source.filename);
    if (msg.source.funcname) m.function(msg.source.funcname);
    m.line(static_cast<uint32_t>(std::max(0, msg.source.line)));
    ch_->write(m);
  }
  void flush_() override {}

 private:
  std::shared_ptr<RosoutPublisher::Channel> ch_;
  std::string name_;
};
}  // namespace

RosoutPublisher::RosoutPublisher(dds::Publisher* pub, TopicCache& topics, const QosTuning& tuning)
    : pub_(pub), channel_(std::make_shared<Channel>()) {
  using Tr = msgs::Traits<rcl_interfaces::msg::Log>;
  dds::TypeSupport type(new Tr::PubSubType());
  auto* topic = topics.get(dds_topic_name(topics::kRosout), type);
  auto qos = writer_qos(QosPreset::kRosout, tuning);
  announce_type_hash(qos, Tr::type_hash());
  writer_ = pub_->create_datawriter(topic, qos);
  if (!writer_) throw std::runtime_error("cannot create the /rosout writer");
  channel_->writer = writer_;
}

RosoutPublisher::~RosoutPublisher() {
  detach_all();
  if (writer_) pub_->delete_datawriter(writer_);
}

void RosoutPublisher::attach(const Logger& logger, const std::string& name) {
  auto sink = std::make_shared<RosoutSink>(channel_, name);
  logger->sinks().push_back(sink);
  attached_.emplace_back(logger, sink);
}

void RosoutPublisher::detach_all() {
  for (auto& [logger, sink] : attached_) {
    auto& sinks = logger->sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), sink), sinks.end());
  }
  attached_.clear();
  std::lock_guard<std::mutex> l(channel_->mu);
  channel_->writer = nullptr;
}

uint64_t RosoutPublisher::published() const {
  std::lock_guard<std::mutex> l(channel_->mu);
  return channel_->published;
}

}  // namespace swarmsight::runtime
