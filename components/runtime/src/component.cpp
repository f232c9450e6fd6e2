#include "swarmsight/runtime/component.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "guid_bytes.hpp"
#include "swarmsight/runtime/qos.hpp"
#include "swarmsight/runtime/topic_cache.hpp"

namespace swarmsight::runtime {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

TopicCache::~TopicCache() {
  for (auto* t : topics_) participant_->delete_topic(t);
}

dds::Topic* TopicCache::get(const std::string& dds_name, dds::TypeSupport type) {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto* t : topics_) {
    if (t->get_name() == dds_name) {
      if (t->get_type_name() != type.get_type_name())
        throw std::runtime_error("topic '" + dds_name + "' is already used with type " + t->get_type_name() + ", not " +
                                 type.get_type_name());
      return t;
    }
  }
  if (!participant_->find_type(type.get_type_name()).empty()) {
    // already registered
  } else if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot register type " + type.get_type_name());
  }
  dds::Topic* t = participant_->create_topic(dds_name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("cannot create topic '" + dds_name + "'");
  topics_.push_back(t);
  return t;
}

/// The DDS side of a subscription: Fast DDS calls this listener on its own
/// threads; it only tells the subscription, which posts a drain job.
struct Component::ReaderPort : public dds::DataReaderListener {
  explicit ReaderPort(std::shared_ptr<SubscriptionBase> s) : subscription(std::move(s)) {}
  void on_data_available(dds::DataReader*) override { subscription->notify(); }
  dds::DataReader* reader = nullptr;  ///< nullptr while an on-demand port is disabled (readers_mu_)
  std::shared_ptr<SubscriptionBase> subscription;
  dds::Topic* topic = nullptr;  ///< what an on-demand reader is created from again
  dds::DataReaderQos qos;
  std::string ros_topic;
};

bool PublisherBase::write(const void* sample) {
  // DataWriter::write takes a non-const pointer but does not modify the sample.
  if (writer_->write(const_cast<void*>(sample))) {
    ++published_;
    return true;
  }
  ++failed_;
  return false;
}

size_t PublisherBase::matched() const {
  // get_matched_subscriptions() is unsupported in Fast DDS 2.9; the status is.
  dds::PublicationMatchedStatus st;
  writer_->get_publication_matched_status(st);
  return static_cast<size_t>(std::max(0, st.current_count));
}

SubscriptionBase::SubscriptionBase(Executor* ex, const GuidPrefix& self_prefix) : executor_(ex), self_(self_prefix) {}

SubscriptionBase::~SubscriptionBase() = default;

void SubscriptionBase::notify() {
  // The reader is not taken from the listener's argument: a late callback of
  // an on-demand reader being deleted would hand back a dangling one.
  if (closed_ || pending_.exchange(true)) return;
  std::weak_ptr<SubscriptionBase> weak = weak_from_this();
  executor_->post([weak] {
    if (auto self = weak.lock()) self->drain();
  });
}

bool SubscriptionBase::take(void* sample, MessageInfo* info) {
  auto* reader = reader_.load();
  if (!reader) return false;
  dds::SampleInfo si;
  while (!closed_ && reader->take_next_sample(sample, &si) == ReturnCode_t::RETCODE_OK) {
    if (!si.valid_data) continue;  // a dispose / unregister notice, no sample
    info->source_time = si.source_timestamp.seconds() + si.source_timestamp.nanosec() * 1e-9;
    info->reception_time = si.reception_timestamp.seconds() + si.reception_timestamp.nanosec() * 1e-9;
    info->taken_time = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    info->sender = to_prefix_bytes(si.sample_identity.writer_guid().guidPrefix);
    info->from_self = info->sender == self_;
    return true;
  }
  return false;
}

bool Component::sent_by_drone(const MessageInfo& info, uint32_t id) const {
  if (!ctx_.bind_senders) return true;
  if (info.from_self) return id == ctx_.drone_id;
  if (!ctx_.discovery) return false;
  const auto who = ctx_.discovery->identity_of(info.sender);
  return who && who->role == "drone" && who->drone_id == id;
}

bool Component::sent_by_drone_or(const MessageInfo& info, uint32_t id, const std::string& role) const {
  if (!ctx_.bind_senders) return true;
  if (info.from_self) return id == ctx_.drone_id;
  if (!ctx_.discovery) return false;
  // One lookup per sample (a simulator's frames arrive at the detection rate).
  const auto who = ctx_.discovery->identity_of(info.sender);
  return who && ((who->role == "drone" && who->drone_id == id) || who->role == role);
}

std::optional<uint32_t> Component::sender_drone(const MessageInfo& info) const {
  if (info.from_self) return ctx_.drone_id;
  if (!ctx_.discovery) return std::nullopt;
  const auto who = ctx_.discovery->identity_of(info.sender);
  if (!who || who->role != "drone") return std::nullopt;
  return who->drone_id;
}

std::string MessageInfo::sender_text() const {
  eprosima::fastrtps::rtps::GuidPrefix_t prefix;
  std::memcpy(prefix.value, sender.data(), sender.size());
  return prefix_text(prefix);  // the form DiscoveryListener gives PeerEvent::guid_prefix
}

Component::Component(ComponentContext ctx) : ctx_(std::move(ctx)), parameters_(std::make_shared<NodeParameters>()) {
  if (!ctx_.participant || !ctx_.clock || !ctx_.executor || !ctx_.topics || !ctx_.logger || !ctx_.blackboard)
    throw std::logic_error("component '" + ctx_.instance_name + "' constructed without a full context");
  parameters_->add(make_builtin_parameters(ctx_.logger, ctx_.clock->is_sim()));
}

Component::~Component() {
  close_ports();
  for (auto id : timers_) ctx_.executor->cancel_timer(id);
  std::lock_guard<std::mutex> lock(readers_mu_);
  for (auto& port : readers_) {
    if (!port->reader) continue;
    port->reader->set_listener(nullptr);
    ctx_.subscriber->delete_datareader(port->reader);
  }
  for (auto* w : writers_) ctx_.publisher->delete_datawriter(w);
}

void Component::close_ports() {
  for (auto& port : readers_) port->subscription->close();
}

std::string Component::resolve_topic(const std::string& ros_topic) const {
  const std::string expanded = expand_topic(ros_topic, ctx_.drone_id);
  const auto it = ctx_.remap.find(expanded);
  return it == ctx_.remap.end() ? expanded : it->second;
}

std::vector<EndpointGuid> Component::reader_guids() const {
  std::vector<EndpointGuid> out;
  std::lock_guard<std::mutex> lock(readers_mu_);
  for (const auto& port : readers_)
    if (port->reader) out.push_back(to_endpoint_guid(port->reader->guid()));
  return out;
}

std::vector<EndpointGuid> Component::writer_guids() const {
  std::vector<EndpointGuid> out;
  for (auto* w : writers_) out.push_back(to_endpoint_guid(w->guid()));
  return out;
}

std::vector<std::pair<std::string, uint64_t>> Component::matched_counts() const {
  std::vector<std::pair<std::string, uint64_t>> out;
  for (size_t k = 0; k < writers_.size(); ++k) {
    dds::PublicationMatchedStatus st;
    writers_[k]->get_publication_matched_status(st);
    out.emplace_back("matched_readers:" + writer_topics_[k], static_cast<uint64_t>(std::max(0, st.current_count)));
  }
  std::lock_guard<std::mutex> lock(readers_mu_);
  for (size_t k = 0; k < readers_.size(); ++k) {
    if (!readers_[k]->reader) continue;  // a disabled on-demand port matches nothing: no count, rather than a 0
    dds::SubscriptionMatchedStatus st;
    readers_[k]->reader->get_subscription_matched_status(st);
    out.emplace_back("matched_writers:" + reader_topics_[k], static_cast<uint64_t>(std::max(0, st.current_count)));
  }
  return out;
}

void Component::enable_subscription(const SubscriptionBase& sub, bool enabled) {
  std::lock_guard<std::mutex> lock(readers_mu_);
  for (auto& port : readers_) {
    if (port->subscription.get() != &sub) continue;
    if (enabled == (port->reader != nullptr)) return;
    if (enabled) {
      port->reader = create_reader_locked(*port);
      ctx_.logger->info("subscribed to {}", port->ros_topic);
    } else {
      // Take() runs on this executor too, so nothing takes from the reader
      // once it is unset; a drain posted before finds no reader.
      port->subscription->set_reader(nullptr);
      port->reader->set_listener(nullptr);
      ctx_.subscriber->delete_datareader(port->reader);
      port->reader = nullptr;
      ctx_.logger->info("unsubscribed from {}", port->ros_topic);
    }
    return;
  }
  throw std::logic_error("enable_subscription: not a subscription of component '" + name() + "'");
}

bool Component::subscription_enabled(const SubscriptionBase& sub) const {
  std::lock_guard<std::mutex> lock(readers_mu_);
  for (const auto& port : readers_)
    if (port->subscription.get() == &sub) return port->reader != nullptr;
  return false;
}

void Component::set_active(bool active, uint64_t term) {
  ctx_.executor->post([this, active, term] {
    leader_term_ = term;
    if (active_.exchange(active) == active) return;
    if (active) {
      ctx_.logger->info("activated");
      on_activate();
    } else {
      ctx_.logger->info("deactivated");
      on_deactivate();
    }
  });
}

uint64_t Component::create_timer(double period_s, std::function<void()> cb) {
  const uint64_t id = ctx_.executor->add_timer(period_s, std::move(cb));
  timers_.push_back(id);
  return id;
}

void Component::cancel_timer(uint64_t id) { ctx_.executor->cancel_timer(id); }

void Component::drop(const std::string& reason, const std::string& detail) {
  const uint64_t n = drops_.add(reason);
  if (drop_log_limiter_.allow(reason))
    ctx_.logger->warn("dropped input ({}, {} so far){}{}", reason, n, detail.empty() ? "" : ": ", detail);
}

GuidPrefix Component::self_prefix() const { return to_prefix_bytes(ctx_.participant->guid().guidPrefix); }

dds::DataWriter* Component::make_writer(const std::string& ros_topic, QosPreset preset,
                                        dds::TopicDataType* type_support, const std::string& ros_type) {
  dds::TypeSupport type(type_support);  // owns it from here
  dds::Topic* topic = ctx_.topics->get(dds_topic_name(ros_topic), type);
  auto qos = writer_qos(preset, ctx_.qos);
  announce_type_hash(qos, msgs::type_hash(ros_type.c_str()));
  dds::DataWriter* w = ctx_.publisher->create_datawriter(topic, qos);
  if (!w) throw std::runtime_error("cannot create writer on '" + ros_topic + "' with QoS " + to_string(preset));
  writers_.push_back(w);
  writer_topics_.push_back(ros_topic);
  ports_.push_back({PortInfo::Direction::kOut, ros_topic, ros_type, preset, ""});
  return w;
}

void Component::make_reader(const std::string& ros_topic, QosPreset preset, dds::TopicDataType* type_support,
                            const std::string& ros_type, std::shared_ptr<SubscriptionBase> subscription, bool enabled,
                            const std::string& note) {
  dds::TypeSupport type(type_support);  // owns it from here
  auto port = std::make_unique<ReaderPort>(std::move(subscription));
  port->topic = ctx_.topics->get(dds_topic_name(ros_topic), type);
  port->qos = reader_qos(preset, ctx_.qos);
  announce_type_hash(port->qos, msgs::type_hash(ros_type.c_str()));
  port->ros_topic = ros_topic;
  std::lock_guard<std::mutex> lock(readers_mu_);
  if (enabled) port->reader = create_reader_locked(*port);
  readers_.push_back(std::move(port));
  reader_topics_.push_back(ros_topic);
  ports_.push_back({PortInfo::Direction::kIn, ros_topic, ros_type, preset, note});
}

dds::DataReader* Component::create_reader_locked(ReaderPort& port) {
  dds::DataReader* r =
      ctx_.subscriber->create_datareader(port.topic, port.qos, &port, dds::StatusMask::data_available());
  if (!r) throw std::runtime_error("cannot create reader on '" + port.ros_topic + "'");
  port.subscription->set_reader(r);
  port.subscription->notify();  // samples that came before set_reader
  return r;
}

}  // namespace swarmsight::runtime
