// foxglove_bridge: the live swarm in Foxglove (foxglove.websocket.v1).
//
//   @component foxglove_bridge
//   in:  /swarm/states            swarmsight_msgs/DroneState       [state]           forwarded as CDR
//   in:  /swarm/detections        swarmsight_msgs/DetectionArray   [event]           forwarded as CDR
//   in:  /swarm/observation_tasks swarmsight_msgs/ObservationTask  [command]         forwarded as CDR
//   in:  /swarm/task_status       swarmsight_msgs/TaskStatus       [event]           forwarded as CDR
//   in:  /swarm/drift             swarmsight_msgs/DriftEstimate    [reliable_state]  forwarded as CDR
//   in:  /swarm/leader            swarmsight_msgs/LeaderState      [reliable_state]  forwarded as CDR
//   in:  /swarm/status            swarmsight_msgs/ComponentStatus  [status]          forwarded as CDR
//   in:  /swarm/markers           visualization_msgs/MarkerArray   [viz]             forwarded as CDR
//   in:  /tf                      tf2_msgs/TFMessage               [tf]              forwarded as CDR
//   in:  /tf_static               tf2_msgs/TFMessage               [tf_static]       late joiners get it
//   in:  /clock                   rosgraph_msgs/Clock              [clock]           and time (opcode 2)
//   in:  /drone_<i>/odometry      nav_msgs/Odometry                [viz]             corrected, i < drones
//   @endcomponent
//
// The readers live on a participant of the bridge's own (same domain and QoS
// as the container's, so the same loopback transport and security): they use
// pass-through type supports registered under the real DDS type names, which
// would collide with the typed readers and writers of the other components of
// the container (viz_bridge in the viz container) on a shared participant. So
// the bytes sent to Foxglove are exactly the serialized payloads that came over
// DDS (encapsulation header + CDR), never re-encoded.
//
// A channel is advertised while its reader has matched at least one writer and
// unadvertised when the last one goes. The WebSocket server (Boost.Beast) runs
// on one thread of its own; DDS listener threads only post to it. Every client
// has a bounded send queue (protocol.hpp, SendQueue): a client that does not
// read loses its oldest messages and never slows the others or grows memory.
#include <chrono>
#include <cstring>
#include <list>
#include <thread>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "swarmsight/foxglove/foxglove_bridge_params.hpp"
#include "swarmsight/foxglove/protocol.hpp"
#include "swarmsight/runtime/dds.hpp"
#include "swarmsight/runtime/raw_cdr_type.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::components {

using namespace swarmsight::runtime;
namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
namespace fg = swarmsight::foxglove;

namespace {

template <class Msg>
std::pair<std::string, uint32_t> dds_type_of() {
  typename msgs::Traits<Msg>::PubSubType t;
  return {t.getName(), t.m_typeSize};
}

uint64_t system_ns() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

}  // namespace

class FoxgloveBridge : public Component {
 public:
  explicit FoxgloveBridge(ComponentContext ctx) : Component(std::move(ctx)) {
    params_ = load_params<fg::FoxgloveBridgeParams>();
    sim_ = clock().is_sim();
    open_participant();
    namespace t = topics;
    using namespace swarmsight_msgs::msg;
    add<DroneState>(t::kStates, QosPreset::kState);
    add<DetectionArray>(t::kDetections, QosPreset::kEvent);
    add<ObservationTask>(t::kObservationTasks, QosPreset::kCommand);
    add<TaskStatus>(t::kTaskStatus, QosPreset::kEvent);
    add<DriftEstimate>(t::kDrift, QosPreset::kReliableState);
    add<LeaderState>(t::kLeader, QosPreset::kReliableState);
    add<ComponentStatus>(t::kStatus, QosPreset::kStatus);
    add<visualization_msgs::msg::MarkerArray>(t::kMarkers, QosPreset::kViz);
    add<tf2_msgs::msg::TFMessage>(t::kTf, QosPreset::kTf);
    add<tf2_msgs::msg::TFMessage>(t::kTfStatic, QosPreset::kTfStatic);
    add<rosgraph_msgs::msg::Clock>(t::kClock, QosPreset::kClock);
    for (int i = 0; i < params_.drones; ++i)
      add<nav_msgs::msg::Odometry>("/" + drone_ns(static_cast<uint32_t>(i)) + "/odometry", QosPreset::kViz);
    start_server();
  }

  ~FoxgloveBridge() override {
    // Readers first (no more posts), then the server thread, then the participant.
    if (participant_) {
      for (auto& r : readers_) {
        r->reader->set_listener(nullptr);
        subscriber_->delete_datareader(r->reader);
        participant_->delete_topic(r->topic);
      }
    }
    ioc_.stop();
    if (io_thread_.joinable()) io_thread_.join();
    sessions_.clear();
    if (participant_) {
      participant_->delete_subscriber(subscriber_);
      dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
  }

  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    return {{"port", static_cast<uint64_t>(bound_port_)},
            {"clients", clients_.load()},
            {"clients_refused", refused_.load()},
            {"received", received_.load()},
            {"sent_frames", sent_.load()},
            {"dropped_slow_client", dropped_slow_.load()}};
  }
  std::string summary() const override {
    return "foxglove ws://" + params_.address + ":" + std::to_string(bound_port_) + ": " +
           std::to_string(received_.load()) + " DDS samples, " + std::to_string(sent_.load()) + " frames sent, " +
           std::to_string(dropped_slow_.load()) + " dropped for slow clients, " + std::to_string(refused_.load()) +
           " clients refused";
  }

 private:
  struct Reader : public dds::DataReaderListener {
    FoxgloveBridge* self = nullptr;
    size_t index = 0;
    std::string ros_topic, ros_type;
    bool is_clock = false;
    dds::Topic* topic = nullptr;
    dds::DataReader* reader = nullptr;
    void on_data_available(dds::DataReader* r) override {
      std::vector<uint8_t> buf;
      dds::SampleInfo si;
      while (r->take_next_sample(&buf, &si) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        if (si.valid_data) self->on_sample(*this, std::move(buf));
    }
    void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& st) override {
      const bool any = st.current_count > 0;
      net::post(self->ioc_, [s = self, this, any] { s->set_advertised(*this, any); });
    }
  };

  struct Session : std::enable_shared_from_this<Session> {
    Session(tcp::socket s, size_t frames, size_t bytes) : ws(std::move(s)), queue(frames, bytes) {}
    websocket::stream<beast::tcp_stream> ws;
    beast::flat_buffer rbuf;
    fg::SendQueue queue;
    fg::ClientState state;
    fg::Frame current;
    bool writing = false, open = false, closing = false;
  };

  void open_participant() {
    // The container's participant QoS (transport, interfaces, initial peers,
    // security) with another name: same network behaviour as every component.
    dds::DomainParticipantQos q = context().participant->get_qos();
    q.name(std::string(q.name().c_str()) + "_foxglove");
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
        context().participant->get_domain_id(), q, nullptr, dds::StatusMask::none());
    if (!participant_) throw std::runtime_error("foxglove_bridge: cannot create its DDS participant");
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (!subscriber_) throw std::runtime_error("foxglove_bridge: cannot create a DDS subscriber");
  }

  template <class Msg>
  void add(const std::string& ros_topic, QosPreset preset) {
    const auto [dds_type, max_size] = dds_type_of<Msg>();
    const std::string ros_type = msgs::Traits<Msg>::ros_name();
    if (participant_->find_type(dds_type).empty()) {
      dds::TypeSupport ts(new runtime::RawCdrType(dds_type, max_size));
      if (ts.register_type(participant_) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("foxglove_bridge: cannot register type " + dds_type);
    }
    auto r = std::make_unique<Reader>();
    r->self = this;
    r->index = readers_.size();
    r->ros_topic = ros_topic;
    r->ros_type = ros_type;
    r->is_clock = ros_topic == topics::kClock;
    r->topic = participant_->create_topic(dds_topic_name(ros_topic), dds_type, dds::TOPIC_QOS_DEFAULT);
    if (!r->topic) throw std::runtime_error("foxglove_bridge: cannot create topic " + ros_topic);
    dds::DataReaderQos qos = reader_qos(preset, context().qos);
    // Payloads of unbounded types (MarkerArray, TFMessage) are reallocated, not preallocated at max size.
    qos.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    r->reader = subscriber_->create_datareader(
        r->topic, qos, r.get(), dds::StatusMask::data_available() << dds::StatusMask::subscription_matched());
    if (!r->reader) throw std::runtime_error("foxglove_bridge: cannot subscribe to " + ros_topic);
    // Served by the bridge's own raw-CDR reader: listed like any other port.
    declare_port(PortInfo::Direction::kIn, ros_topic, ros_type, preset);
    readers_.push_back(std::move(r));
    channel_of_.push_back(0);
  }

  // ---- DDS threads ----
  void on_sample(const Reader& r, std::vector<uint8_t> bytes) {
    ++received_;
    uint64_t t = system_ns();
    if (r.is_clock && sim_) {
      if (auto ns = fg::clock_cdr_to_ns(bytes.data(), bytes.size())) {
        sim_ns_ = *ns;
        net::post(ioc_, [this, ns = *ns] { broadcast_time(ns); });
      } else {
        drop_later("bad_clock", "a /clock sample that is not a CDR rosgraph_msgs/Clock");
      }
    }
    if (sim_) t = sim_ns_.load();
    net::post(ioc_, [this, i = r.index, t, b = std::move(bytes)] { forward(i, t, b); });
  }

  /// drop() from the server or a DDS thread: counted on the component's executor.
  void drop_later(std::string reason, std::string detail) {
    executor().post([this, r = std::move(reason), d = std::move(detail)] { drop(r, d); });
  }

  // ---- server thread ----
  void set_advertised(const Reader& r, bool any) {
    uint32_t& ch = channel_of_[r.index];
    if (any && ch == 0) {
      auto c = channels_.add(r.ros_topic, r.ros_type);
      if (!c) {
        drop_later("no_definition", r.ros_type + " has no embedded message definition: " + r.ros_topic + " not served");
        return;
      }
      ch = c->id;
      for (auto& s : sessions_) send(*s, fg::advertise_json({*c}), false);
    } else if (!any && ch != 0) {
      channels_.remove(r.ros_topic);
      for (auto& s : sessions_) {
        s->state.channel_removed(ch);
        send(*s, fg::unadvertise_json({ch}), false);
      }
      ch = 0;
    }
  }

  void forward(size_t index, uint64_t t, const std::vector<uint8_t>& bytes) {
    const uint32_t ch = channel_of_[index];
    if (ch == 0) return;  // not advertised (no writer matched yet): nobody can be subscribed
    for (auto& s : sessions_)
      for (uint32_t sub : s->state.subscriptions_of(ch))
        send(*s, fg::message_data_frame(sub, t, bytes.data(), bytes.size()), true, true);
  }

  void broadcast_time(uint64_t ns) {
    for (auto& s : sessions_) send(*s, fg::time_frame(ns), true, true);
  }

  void send(Session& s, std::string text, bool droppable) {
    send(s, std::vector<uint8_t>(text.begin(), text.end()), droppable, false);
  }
  void send(Session& s, std::vector<uint8_t> bytes, bool droppable, bool binary) {
    if (!s.open || s.closing) return;
    dropped_slow_ += s.queue.push(fg::Frame{binary, std::move(bytes)}, droppable);
    pump(s);
  }

  void pump(Session& s) {
    if (s.writing || !s.open || s.closing) return;
    auto f = s.queue.pop();
    if (!f) return;
    s.writing = true;
    s.current = std::move(*f);
    s.ws.binary(s.current.binary);
    s.ws.async_write(net::buffer(s.current.bytes), [this, self = s.shared_from_this()](beast::error_code ec, size_t) {
      self->writing = false;
      if (ec) return close(*self);
      ++sent_;
      pump(*self);
    });
  }

  void close(Session& s) {
    if (s.closing) return;
    s.closing = true;
    beast::error_code ec;
    beast::get_lowest_layer(s.ws).socket().close(ec);
    sessions_.remove_if([&](const std::shared_ptr<Session>& p) { return p.get() == &s; });
    clients_ = sessions_.size();
  }

  void start_server() {
    const auto addr = net::ip::make_address(params_.address);  // throws for a malformed address
    tcp::endpoint ep(addr, static_cast<unsigned short>(params_.port));
    acceptor_.open(ep.protocol());
    acceptor_.set_option(net::socket_base::reuse_address(true));
    boost::system::error_code ec;
    acceptor_.bind(ep, ec);
    if (ec)
      throw std::runtime_error("foxglove_bridge: cannot listen on " + params_.address + ":" +
                               std::to_string(params_.port) + ": " + ec.message());
    acceptor_.listen();
    bound_port_ = acceptor_.local_endpoint().port();
    log()->info("{}", "foxglove_bridge: serving " + std::string(fg::kSubprotocol) + " on ws://" + params_.address +
                          ":" + std::to_string(bound_port_));
    do_accept();
    io_thread_ = std::thread([this] {
      for (;;) {
        try {
          ioc_.run();
          return;
        } catch (const std::exception& e) {
          log()->error("{}", std::string("foxglove_bridge: server thread: ") + e.what());
        }
      }
    });
  }

  void do_accept() {
    acceptor_.async_accept([this](beast::error_code ec, tcp::socket sock) {
      if (ec) return;
      auto s = std::make_shared<Session>(std::move(sock), static_cast<size_t>(params_.queue_frames),
                                         static_cast<size_t>(params_.queue_bytes));
      s->ws.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
        res.set(beast::http::field::sec_websocket_protocol, fg::kSubprotocol);
        res.set(beast::http::field::server, "swarmsight foxglove_bridge");
      }));
      s->ws.async_accept([this, s](beast::error_code aec) { on_open(s, aec); });
      do_accept();
    });
  }

  void on_open(const std::shared_ptr<Session>& s, beast::error_code ec) {
    if (ec) return;
    beast::get_lowest_layer(s->ws).expires_never();
    if (sessions_.size() >= static_cast<size_t>(params_.max_clients)) {
      // Bound on clients: tell it why, then close (the protocol's error status).
      ++refused_;
      drop_later("client_refused", "more than max_clients = " + std::to_string(params_.max_clients));
      auto msg = std::make_shared<std::string>(fg::status_json(
          fg::StatusLevel::kError, "too many clients (max_clients = " + std::to_string(params_.max_clients) + ")"));
      s->ws.text(true);
      s->ws.async_write(net::buffer(*msg), [s, msg](beast::error_code, size_t) {
        s->ws.async_close(websocket::close_code::try_again_later, [s](beast::error_code) {});
      });
      return;
    }
    s->open = true;
    sessions_.push_back(s);
    clients_ = sessions_.size();
    send(*s, fg::server_info_json("swarmsight foxglove_bridge", sim_, std::to_string(system_ns())), false);
    const auto all = channels_.all();
    if (!all.empty()) send(*s, fg::advertise_json(all), false);
    do_read(s);
  }

  void do_read(const std::shared_ptr<Session>& s) {
    s->ws.async_read(s->rbuf, [this, s](beast::error_code ec, size_t) {
      if (ec) return close(*s);
      const bool text = s->ws.got_text();
      std::string msg = beast::buffers_to_string(s->rbuf.data());
      s->rbuf.consume(s->rbuf.size());
      if (!text) {
        drop_later("client_binary", "client binary ops (publish, service calls) are not served");
        send(*s, fg::status_json(fg::StatusLevel::kWarning, "binary client messages are not supported"), false);
      } else {
        try {
          for (auto& st : s->state.apply(fg::parse_client_message(msg), channels_)) send(*s, st, false);
        } catch (const std::exception& e) {
          drop_later("bad_client_message", e.what());
          send(*s, fg::status_json(fg::StatusLevel::kError, e.what()), false);
        }
      }
      if (!s->closing) do_read(s);
    });
  }

  fg::FoxgloveBridgeParams params_;
  bool sim_ = false;
  std::atomic<uint64_t> sim_ns_{0};
  dds::DomainParticipant* participant_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::vector<std::unique_ptr<Reader>> readers_;
  // Below: touched on the server thread only (after construction).
  std::vector<uint32_t> channel_of_;  ///< reader index -> advertised channel id (0 = none)
  fg::ChannelTable channels_;
  std::list<std::shared_ptr<Session>> sessions_;
  net::io_context ioc_{1};
  tcp::acceptor acceptor_{ioc_};
  std::thread io_thread_;
  unsigned short bound_port_ = 0;
  std::atomic<uint64_t> clients_{0}, refused_{0}, received_{0}, sent_{0}, dropped_slow_{0};
};

}  // namespace swarmsight::components

SWARMSIGHT_REGISTER_COMPONENT(swarmsight::components::FoxgloveBridge, "foxglove_bridge")
