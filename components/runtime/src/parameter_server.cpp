#include "swarmsight/runtime/parameter_server.hpp"

#include <atomic>
#include <deque>
#include <mutex>
#include <set>
#include <stdexcept>

#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/WriteParams.h>

namespace swarmsight::runtime {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace srv = rcl_interfaces::srv;
using eprosima::fastrtps::types::ReturnCode_t;

// ---------------------------------------------------------------------------
// /parameter_events
// ---------------------------------------------------------------------------

ParameterEventPublisher::ParameterEventPublisher(dds::Publisher* pub, TopicCache& topics, const QosTuning& tuning,
                                                 Clock& clock)
    : pub_(pub), clock_(clock) {
  using Tr = msgs::Traits<rcl::ParameterEvent>;
  dds::TypeSupport type(new Tr::PubSubType());
  auto* topic = topics.get(dds_topic_name(topics::kParameterEvents), type);
  auto qos = writer_qos(QosPreset::kParameterEvents, tuning);
  announce_type_hash(qos, Tr::type_hash());
  writer_ = pub_->create_datawriter(topic, qos);
  if (!writer_) throw std::runtime_error("cannot create the /parameter_events writer");
}

ParameterEventPublisher::~ParameterEventPublisher() {
  if (writer_) pub_->delete_datawriter(writer_);
}

void ParameterEventPublisher::publish(const std::string& node, const std::vector<rcl::Parameter>& new_params,
                                      const std::vector<rcl::Parameter>& changed) {
  rcl::ParameterEvent e;
  e.stamp(to_msg_time(clock_.now()));
  e.node(node);
  e.new_parameters(new_params);
  e.changed_parameters(changed);
  writer_->write(&e);
}

// ---------------------------------------------------------------------------
// One service: request reader + reply writer, matched by sample identity
// ---------------------------------------------------------------------------

class ServiceBase {
 public:
  virtual ~ServiceBase() = default;
  virtual rtps::GUID_t reader_guid() const = 0;
  virtual rtps::GUID_t writer_guid() const = 0;
  std::atomic<uint64_t> answered{0};
  std::atomic<uint64_t> dropped{0};
};

namespace {

// RTPS 9.3.1.2 entity kinds: readers have this bit set, writers not (rmw_response.cpp uses it
// to tell a reply-reader GUID from a request-writer GUID in related_sample_identity).
constexpr uint8_t kEntityIdIsReaderBit = 0x04;

template <class Req, class Resp>
class RosService : public ServiceBase,
                   public dds::DataReaderListener,
                   public dds::DataWriterListener,
                   public std::enable_shared_from_this<RosService<Req, Resp>> {
 public:
  using Handler = std::function<Resp(const Req&)>;

  RosService(dds::Publisher* pub, dds::Subscriber* sub, TopicCache& topics, Executor& ex, const QosTuning& tuning,
             const std::string& ros_service, Handler handler)
      : pub_(pub), sub_(sub), ex_(ex), handler_(std::move(handler)) {
    using ReqTr = msgs::Traits<Req>;
    using RespTr = msgs::Traits<Resp>;
    dds::TypeSupport req_type(new typename ReqTr::PubSubType());
    dds::TypeSupport resp_type(new typename RespTr::PubSubType());
    auto* req_topic = topics.get(dds_request_topic(ros_service), req_type);
    auto* resp_topic = topics.get(dds_reply_topic(ros_service), resp_type);
    auto wq = writer_qos(QosPreset::kService, tuning);
    announce_type_hash(wq, RespTr::type_hash());  // rmw_fastrtps: the response type's hash on the reply writer
    writer_ = pub_->create_datawriter(resp_topic, wq, this, dds::StatusMask::publication_matched());
    auto rq = reader_qos(QosPreset::kService, tuning);
    announce_type_hash(rq, ReqTr::type_hash());
    reader_ = sub_->create_datareader(req_topic, rq, nullptr, dds::StatusMask::none());
    if (!writer_ || !reader_) throw std::runtime_error("cannot create the endpoints of service " + ros_service);
  }

  /// Listens only once the shared_ptr exists (the listener posts weak references).
  void enable() { reader_->set_listener(this, dds::StatusMask::data_available()); }

  ~RosService() override {
    reader_->set_listener(nullptr);
    writer_->set_listener(nullptr);
    sub_->delete_datareader(reader_);
    pub_->delete_datawriter(writer_);
  }

  rtps::GUID_t reader_guid() const override { return reader_->guid(); }
  rtps::GUID_t writer_guid() const override { return writer_->guid(); }

  void on_data_available(dds::DataReader*) override {
    if (pending_.exchange(true)) return;
    std::weak_ptr<RosService> weak = this->weak_from_this();
    ex_.post([weak] {
      if (auto self = weak.lock()) self->drain();
    });
  }

  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& st) override {
    const rtps::GUID_t reader = rtps::iHandle2GUID(st.last_subscription_handle);
    {
      std::lock_guard<std::mutex> l(mu_);
      if (st.current_count_change > 0) matched_.insert(reader);
      else if (st.current_count_change < 0) matched_.erase(reader);
      if (waiting_.empty()) return;
    }
    std::weak_ptr<RosService> weak = this->weak_from_this();
    ex_.post([weak] {
      if (auto self = weak.lock()) self->flush_waiting();
    });
  }

 private:
  struct Reply {
    Resp resp;
    rtps::SampleIdentity related;
    std::chrono::steady_clock::time_point since;
  };

  void drain() {
    pending_ = false;
    Req req;
    dds::SampleInfo si;
    while (reader_->take_next_sample(&req, &si) == ReturnCode_t::RETCODE_OK) {
      if (!si.valid_data) continue;
      // rmw_fastrtps __rmw_take_request: the request's identity, with the writer GUID
      // replaced by the client's reply-reader GUID when the client sent one.
      rtps::SampleIdentity related = si.sample_identity;
      const rtps::GUID_t& reply_reader = si.related_sample_identity.writer_guid();
      if (reply_reader != rtps::GUID_t::unknown()) related.writer_guid() = reply_reader;
      Reply r{handler_(req), related, std::chrono::steady_clock::now()};
      ++answered;
      send_or_wait(std::move(r));
    }
  }

  void send_or_wait(Reply r) {
    const rtps::GUID_t& g = r.related.writer_guid();
    const bool is_reader = (g.entityId.value[3] & kEntityIdIsReaderBit) != 0;
    {
      // Checked and queued under one lock with on_publication_matched: a match either is
      // seen here or finds the reply queued and flushes it.
      std::lock_guard<std::mutex> l(mu_);
      if (is_reader && !matched_.count(g)) {
        if (waiting_.size() >= kMaxWaiting) {
          waiting_.pop_front();
          ++dropped;
        }
        waiting_.push_back(std::move(r));
        return;
      }
    }
    write(r);
  }

  void flush_waiting() {
    std::deque<Reply> ready;
    {
      std::lock_guard<std::mutex> l(mu_);
      const auto now = std::chrono::steady_clock::now();
      for (auto it = waiting_.begin(); it != waiting_.end();) {
        if (matched_.count(it->related.writer_guid())) {
          ready.push_back(std::move(*it));
          it = waiting_.erase(it);
        } else if (now - it->since > std::chrono::duration<double>(kReplyWaitS)) {
          ++dropped;
          it = waiting_.erase(it);
        } else {
          ++it;
        }
      }
    }
    for (auto& r : ready) write(r);
  }

  void write(Reply& r) {
    rtps::WriteParams wp;
    wp.related_sample_identity(r.related);
    writer_->write(&r.resp, wp);
  }

  dds::Publisher* pub_;
  dds::Subscriber* sub_;
  Executor& ex_;
  Handler handler_;
  dds::DataWriter* writer_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  std::atomic<bool> pending_{false};
  std::mutex mu_;
  std::set<rtps::GUID_t> matched_;
  std::deque<Reply> waiting_;
  static constexpr size_t kMaxWaiting = 64;
};

template <class Req, class Resp>
std::shared_ptr<ServiceBase> make_service(dds::Publisher* pub, dds::Subscriber* sub, TopicCache& topics, Executor& ex,
                                          const QosTuning& tuning, const std::string& name,
                                          std::function<Resp(const Req&)> handler) {
  auto s = std::make_shared<RosService<Req, Resp>>(pub, sub, topics, ex, tuning, name, std::move(handler));
  s->enable();
  return s;
}

std::string full_node_name(const std::string& ns, const std::string& name) {
  return (ns.empty() || ns == "/") ? "/" + name : ns + "/" + name;
}

}  // namespace

// ---------------------------------------------------------------------------
// The six parameter services
// ---------------------------------------------------------------------------

ParameterServer::ParameterServer(dds::Publisher* pub, dds::Subscriber* sub, TopicCache& topics, Executor& ex,
                                 const QosTuning& tuning, const std::string& node_namespace,
                                 const std::string& node_name, std::shared_ptr<NodeParameters> params,
                                 ParameterEventPublisher* events)
    : node_(full_node_name(node_namespace, node_name)), params_(std::move(params)), events_(events) {
  auto* p = params_.get();
  const std::string base = node_ + "/";
  services_.push_back(make_service<srv::ListParameters_Request, srv::ListParameters_Response>(
      pub, sub, topics, ex, tuning, base + "list_parameters", [p](const srv::ListParameters_Request& q) {
        srv::ListParameters_Response r;
        r.result(p->list(q.prefixes(), q.depth()));
        return r;
      }));
  services_.push_back(make_service<srv::GetParameters_Request, srv::GetParameters_Response>(
      pub, sub, topics, ex, tuning, base + "get_parameters", [p](const srv::GetParameters_Request& q) {
        srv::GetParameters_Response r;
        for (const auto& n : q.names()) r.values().push_back(p->get(n));
        return r;
      }));
  services_.push_back(make_service<srv::GetParameterTypes_Request, srv::GetParameterTypes_Response>(
      pub, sub, topics, ex, tuning, base + "get_parameter_types", [p](const srv::GetParameterTypes_Request& q) {
        srv::GetParameterTypes_Response r;
        for (const auto& n : q.names()) r.types().push_back(p->get(n).type());
        return r;
      }));
  services_.push_back(make_service<srv::DescribeParameters_Request, srv::DescribeParameters_Response>(
      pub, sub, topics, ex, tuning, base + "describe_parameters", [p](const srv::DescribeParameters_Request& q) {
        srv::DescribeParameters_Response r;
        for (const auto& n : q.names()) r.descriptors().push_back(p->describe(n));
        return r;
      }));
  services_.push_back(make_service<srv::SetParameters_Request, srv::SetParameters_Response>(
      pub, sub, topics, ex, tuning, base + "set_parameters", [this, p](const srv::SetParameters_Request& q) {
        srv::SetParameters_Response r;
        std::vector<rcl::Parameter> changed;
        r.results(p->set(q.parameters(), &changed));
        if (!changed.empty() && events_) events_->publish(node_, {}, changed);
        return r;
      }));
  services_.push_back(make_service<srv::SetParametersAtomically_Request, srv::SetParametersAtomically_Response>(
      pub, sub, topics, ex, tuning, base + "set_parameters_atomically",
      [this, p](const srv::SetParametersAtomically_Request& q) {
        srv::SetParametersAtomically_Response r;
        std::vector<rcl::Parameter> changed;
        r.result(p->set_atomically(q.parameters(), &changed));
        if (!changed.empty() && events_) events_->publish(node_, {}, changed);
        return r;
      }));
  if (events_) {
    std::vector<rcl::Parameter> all;
    for (const auto& n : params_->names()) {
      rcl::Parameter x;
      x.name(n);
      x.value(params_->get(n));
      all.push_back(x);
    }
    events_->publish(node_, all, {});
  }
}

ParameterServer::~ParameterServer() = default;

std::vector<rtps::GUID_t> ParameterServer::reader_guids() const {
  std::vector<rtps::GUID_t> out;
  for (const auto& s : services_) out.push_back(s->reader_guid());
  return out;
}

std::vector<rtps::GUID_t> ParameterServer::writer_guids() const {
  std::vector<rtps::GUID_t> out;
  for (const auto& s : services_) out.push_back(s->writer_guid());
  return out;
}

uint64_t ParameterServer::answered() const {
  uint64_t n = 0;
  for (const auto& s : services_) n += s->answered;
  return n;
}

uint64_t ParameterServer::replies_dropped() const {
  uint64_t n = 0;
  for (const auto& s : services_) n += s->dropped;
  return n;
}

}  // namespace swarmsight::runtime
