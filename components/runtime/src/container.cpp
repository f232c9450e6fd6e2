#include "swarmsight/runtime/container.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "guid_bytes.hpp"
#include "swarmsight/runtime/parameter_server.hpp"
#include "swarmsight/runtime/registry.hpp"
#include "swarmsight/runtime/ros_discovery.hpp"
#include "swarmsight/runtime/rosout.hpp"

namespace swarmsight::runtime {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// ---------------------------------------------------------------------------
// Config
// ---------------------------------------------------------------------------

namespace {
void check_keys(const YAML::Node& n, const std::set<std::string>& known, const std::string& where) {
  if (!n.IsMap()) throw params::ParamError(where + ": must be a YAML map");
  for (const auto& kv : n) {
    // A list or map as a key threw YAML::BadConversion out of from_yaml
    // (found by tests/fuzz/container_yaml_fuzz.cpp).
    if (!kv.first.IsScalar()) throw params::ParamError(where + ": a key must be a string, not a list or map");
    const auto k = kv.first.as<std::string>();
    if (!known.count(k)) {
      std::string list;
      for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
      throw params::ParamError(where + ": unknown key '" + k + "' (known: " + list + ")");
    }
  }
}
}  // namespace

ContainerConfig ContainerConfig::from_yaml(const YAML::Node& root, const std::string& source, uint32_t drone_id) {
  ContainerConfig c;
  c.source = source;
  c.drone_id = drone_id;
  if (!root || root.IsNull()) throw params::ParamError(source + ": empty container config");
  check_keys(root, {"container", "dds", "components", "remap"}, source);
  c.settings = params::load<ContainerSettings>(root["container"], source + ": container");
  // ROS 2 naming rules now, not as nodes that ROS 2 tools silently drop later.
  if (!c.settings.node_namespace.empty()) {
    try {
      check_node_namespace(c.settings.node_namespace);
    } catch (const std::invalid_argument& e) {
      throw params::ParamError(source + ": container: key 'node_namespace' = '" + c.settings.node_namespace +
                               "' violates rule: " + e.what());
    }
  }
  try {
    check_node_name(c.settings.node_name);
  } catch (const std::invalid_argument& e) {
    throw params::ParamError(source + ": container: key 'node_name' = '" + c.settings.node_name +
                             "' violates rule: " + e.what());
  }
  c.dds = params::load<DdsConfig>(root["dds"], source + ": dds");
  // remap: {"~/vio/odometry": "/mavros/odometry/out", ...}: a real drone's VIO in and
  // yaw commands out, without a line of component code changing.
  if (const YAML::Node rm = root["remap"]; rm && !rm.IsNull()) {
    if (!rm.IsMap()) throw params::ParamError(source + ": 'remap' must be a map from a component's topic to the real one");
    for (const auto& kv : rm) {
      if (!kv.first.IsScalar()) throw params::ParamError(source + ": remap: a key must be a topic name (a string)");
      const std::string from = kv.first.as<std::string>();
      if (!kv.second.IsScalar())
        throw params::ParamError(source + ": remap: key '" + from + "' must map to a topic name (a string)");
      const std::string to = kv.second.as<std::string>();
      const std::string from_x = expand_topic(from, drone_id), to_x = expand_topic(to, drone_id);
      try {
        dds_topic_name(from_x);
      } catch (const std::invalid_argument& e) {
        throw params::ParamError(source + ": remap: key '" + from + "' is not a topic name: " + e.what());
      }
      try {
        dds_topic_name(to_x);
      } catch (const std::invalid_argument& e) {
        throw params::ParamError(source + ": remap: key '" + from + "' -> '" + to + "': " + e.what());
      }
      if (!c.remap.emplace(from_x, to_x).second)
        throw params::ParamError(source + ": remap: key '" + from + "' is remapped twice");
    }
  }
  const YAML::Node comps = root["components"];
  if (comps && !comps.IsNull()) {
    if (!comps.IsSequence()) throw params::ParamError(source + ": 'components' must be a list");
    std::set<std::string> names;
    for (size_t i = 0; i < comps.size(); ++i) {
      const std::string where = source + ": components[" + std::to_string(i) + "]";
      const YAML::Node n = comps[i];
      check_keys(n, {"component", "name", "log_level", "dedicated_thread", "params"}, where);
      ComponentSpec s;
      if (!n["component"] || !n["component"].IsScalar())
        throw params::ParamError(where + ": missing key 'component' (the registered component name)");
      s.component = n["component"].as<std::string>();
      if ((n["name"] && !n["name"].IsScalar()) || (n["log_level"] && !n["log_level"].IsScalar()))
        throw params::ParamError(where + ": keys 'name' and 'log_level' must be strings");
      s.name = n["name"] ? n["name"].as<std::string>() : s.component;
      if (n["log_level"]) {
        s.log_level = n["log_level"].as<std::string>();
        try {
          parse_level(s.log_level);
        } catch (const std::invalid_argument& e) {
          throw params::ParamError(where + ": key 'log_level' = " + s.log_level + " violates rule: " + e.what());
        }
      }
      if (n["dedicated_thread"]) {
        try {
          s.dedicated_thread = n["dedicated_thread"].as<bool>();
        } catch (const YAML::Exception&) {
          throw params::ParamError(where + ": key 'dedicated_thread' has the wrong type: expected bool");
        }
      }
      try {
        check_node_name(s.name);  // the component is a ROS node of that name
      } catch (const std::invalid_argument& e) {
        throw params::ParamError(where + ": " + (n["name"] ? "key 'name'" : "component '" + s.component + "' (its default name)") +
                                 " = '" + s.name + "' violates rule: " + e.what() + " (set 'name:' to a valid one)");
      }
      if (s.name == c.settings.node_name)
        throw params::ParamError(where + ": component name '" + s.name + "' is the container's own node name (set 'name:')");
      if (n["params"]) s.params = n["params"];  // assigning a missing (invalid) node would throw
      if (!names.insert(s.name).second)
        throw params::ParamError(where + ": duplicate component name '" + s.name + "' (set 'name:' to tell them apart)");
      c.components.push_back(std::move(s));
    }
  }
  return c;
}

std::string ContainerConfig::ros_namespace() const {
  return settings.node_namespace.empty() ? "/" + drone_ns(drone_id) : settings.node_namespace;
}

ContainerConfig ContainerConfig::from_file(const std::string& path, uint32_t drone_id) {
  std::ifstream f(path);
  if (!f) throw params::ParamError(path + ": cannot open container config");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw params::ParamError(path + ": invalid YAML: " + e.what());
  }
  return from_yaml(root, path, drone_id);
}

std::string discovery_summary(size_t max_known, size_t expected, double complete_at_s) {
  if (complete_at_s >= 0.0) {
    char t[32];
    std::snprintf(t, sizeof(t), "%.1f", complete_at_s);
    return "discovery knew all " + std::to_string(expected) + " peers (" + t + " s after start)";
  }
  return "discovery knew at most " + std::to_string(max_known) + " of " + std::to_string(expected) +
         " peers (INCOMPLETE)";
}

// ---------------------------------------------------------------------------
// Container
// ---------------------------------------------------------------------------

// /clock going backwards (a reordered sample, a simulator restart) is refused
// by Clock::set_sim_time: the components' time never goes back. It is logged
// (the first and every 100th) and counted on /swarm/status as the
// "container" entry's clock.backwards (docs/reliability.md).
class Container::ClockListener : public dds::DataReaderListener {
 public:
  ClockListener(Clock& c, Logger log) : clock_(c), log_(std::move(log)) {}
  void on_data_available(dds::DataReader* r) override {
    rosgraph_msgs::msg::Clock m;
    dds::SampleInfo si;
    while (r->take_next_sample(&m, &si) == ReturnCode_t::RETCODE_OK) {
      if (!si.valid_data) continue;
      const double t = from_msg_time(m.clock());
      if (clock_.set_sim_time(t)) continue;
      const uint64_t n = clock_.sim_time_backwards();
      if (n % 100 == 1)
        log_->warn("/clock went backwards: {:.6f} s after {:.6f} s, ignored ({} time(s) so far; time never goes "
                   "back: restart the containers with a restarted simulator)",
                   t, clock_.now(), n);
    }
  }

 private:
  Clock& clock_;
  Logger log_;
};

Container::Container(ContainerConfig cfg)
    : cfg_(std::move(cfg)), clock_(cfg_.settings.use_sim_time ? Clock::Source::kSim : Clock::Source::kSystem) {
  logger_ = make_logger(drone_ns(cfg_.drone_id) + ".container", cfg_.settings.log_level);
  ParticipantIdentity id{cfg_.drone_id, cfg_.settings.can_lead, cfg_.settings.role};
  participant_ = create_participant(cfg_.dds, drone_ns(cfg_.drone_id), id, &discovery_listener_);
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw std::runtime_error("cannot create DDS publisher/subscriber");
  topics_ = std::make_unique<TopicCache>(participant_);
  main_executor_ = std::make_unique<Executor>(drone_ns(cfg_.drone_id) + ".main", clock_);
  main_executor_->on_callback_error([this](const std::string& e) { logger_->error("callback threw: {}", e); });
  if (cfg_.settings.rosout) {
    rosout_ = std::make_unique<RosoutPublisher>(publisher_, *topics_, cfg_.dds.qos_tuning());
    rosout_->attach(logger_, ros_logger_name(node_namespace(), cfg_.settings.node_name));
  }
  if (cfg_.settings.parameter_services)
    parameter_events_ = std::make_unique<ParameterEventPublisher>(publisher_, *topics_, cfg_.dds.qos_tuning(), clock_);

  if (clock_.is_sim()) {
    dds::TypeSupport type(new msgs::Traits<rosgraph_msgs::msg::Clock>::PubSubType());
    auto* topic = topics_->get(dds_topic_name(topics::kClock), type);
    clock_listener_ = std::make_unique<ClockListener>(clock_, logger_);
    auto qos = reader_qos(QosPreset::kClock, cfg_.dds.qos_tuning());
    announce_type_hash(qos, msgs::Traits<rosgraph_msgs::msg::Clock>::type_hash());
    clock_reader_ = subscriber_->create_datareader(topic, qos, clock_listener_.get(), dds::StatusMask::data_available());
    if (!clock_reader_) throw std::runtime_error("cannot subscribe to /clock");
  }
  if (cfg_.settings.status_period_s > 0.0) {
    dds::TypeSupport type(new msgs::Traits<swarmsight_msgs::msg::ComponentStatus>::PubSubType());
    auto* topic = topics_->get(dds_topic_name(topics::kStatus), type);
    auto qos = writer_qos(QosPreset::kStatus, cfg_.dds.qos_tuning());
    announce_type_hash(qos, msgs::Traits<swarmsight_msgs::msg::ComponentStatus>::type_hash());
    status_writer_ = publisher_->create_datawriter(topic, qos);
    status_throttle_ = StatusThrottle(cfg_.settings.status_heartbeat_s);
  }
  if (cfg_.settings.ros_discovery_info) {
    const bool automatic = cfg_.settings.ros_discovery_layout == "auto";
    // auto: jazzy until a ROS 2 participant's own message says otherwise;
    // swarmsight participants (USER_DATA identity) do not count.
    ros_discovery_ = std::make_unique<RosDiscoveryPublisher>(
        publisher_,
        automatic ? RosDiscoveryLayout::kJazzy : ros_discovery_layout_from_string(cfg_.settings.ros_discovery_layout),
        automatic, [this](const std::string& prefix) { return discovery_.live_peers().count(prefix) > 0; });
  }
}

Container::~Container() { shutdown(); }

void Container::load() {
  const auto search = component_search_path();
  for (const auto& spec : cfg_.components) {
    try {
      load_component_library(spec.component, search);
      const ComponentFactory* f = ComponentRegistry::instance().find(spec.component);
      ComponentContext ctx;
      ctx.type_name = spec.component;
      ctx.instance_name = spec.name;
      ctx.drone_id = cfg_.drone_id;
      ctx.participant = participant_;
      ctx.publisher = publisher_;
      ctx.subscriber = subscriber_;
      ctx.topics = topics_.get();
      ctx.clock = &clock_;
      ctx.qos = cfg_.dds.qos_tuning();
      ctx.params = spec.params;
      ctx.params_owner = "component '" + spec.name + "' (" + cfg_.source + ")";
      ctx.logger = make_logger(drone_ns(cfg_.drone_id) + "." + spec.name,
                               spec.log_level.empty() ? cfg_.settings.log_level : spec.log_level);
      // Before the constructor runs, so what it logs reaches /rosout too.
      if (rosout_) rosout_->attach(ctx.logger, ros_logger_name(node_namespace(), spec.name));
      ctx.can_lead = cfg_.settings.can_lead;
      ctx.bind_senders = cfg_.settings.bind_senders;
      ctx.blackboard = &blackboard_;
      ctx.discovery = &discovery_;
      ctx.remap = cfg_.remap;
      ctx.set_leader = [this](bool l, uint64_t term) { set_leader(l, term); };
      if (spec.dedicated_thread) {
        dedicated_executors_.push_back(std::make_unique<Executor>(drone_ns(cfg_.drone_id) + "." + spec.name, clock_));
        auto logger = ctx.logger;
        dedicated_executors_.back()->on_callback_error(
            [logger](const std::string& e) { logger->error("callback threw: {}", e); });
        ctx.executor = dedicated_executors_.back().get();
      } else {
        ctx.executor = main_executor_.get();
      }
      std::unique_ptr<Component> c;
      try {
        c = (*f)(std::move(ctx));
      } catch (const std::exception& e) {
        throw LoadError("component '" + spec.name + "' (" + spec.component + "): constructor failed: " + e.what());
      }
      logger_->info("loaded component '{}' ({}){}", spec.name, spec.component,
                    c->leader_only() ? " [leader-only]" : "");
      components_.push_back(std::move(c));
    } catch (const std::exception& e) {
      const std::string msg = e.what();
      if (cfg_.settings.on_load_error == "exit") throw LoadError(msg);
      logger_->error("{} (continuing without it: on_load_error = continue)", msg);
      failures_.push_back(msg);
    }
  }
  if (cfg_.settings.parameter_services) start_parameter_services();
}

std::string Container::node_namespace() const { return cfg_.ros_namespace(); }

void Container::start_parameter_services() {
  if (!parameter_servers_.empty()) return;
  const auto tuning = cfg_.dds.qos_tuning();
  container_parameters_ = std::make_shared<NodeParameters>();
  container_parameters_->add(make_builtin_parameters(logger_, clock_.is_sim()));
  parameter_servers_.push_back(std::make_unique<ParameterServer>(publisher_, subscriber_, *topics_, *main_executor_,
                                                                 tuning, node_namespace(), cfg_.settings.node_name,
                                                                 container_parameters_, parameter_events_.get()));
  for (const auto& c : components_)
    parameter_servers_.push_back(std::make_unique<ParameterServer>(publisher_, subscriber_, *topics_,
                                                                   *main_executor_, tuning, node_namespace(),
                                                                   c->name(), c->parameters(),
                                                                   parameter_events_.get()));
}

void Container::start() {
  if (started_) return;
  started_ = true;
  main_executor_->start();
  for (auto& e : dedicated_executors_) e->start();
  if (status_writer_) status_timer_ = main_executor_->add_timer(cfg_.settings.status_period_s, [this] { publish_status(); });
  if (ros_discovery_) {
    publish_ros_discovery();
    // Ports are made in constructors, so this rarely changes; the check is cheap.
    ros_discovery_timer_ = main_executor_->add_timer(1.0, [this] { publish_ros_discovery(); });
  }
  if (cfg_.settings.leader == "on") set_leader(true, 1);
  if (cfg_.dds.swarm_size > 0) {
    // Every participant event at debug level: which peer is missing, and whether it came and went.
    discovery_.subscribe([this](const PeerEvent& e) {
      const char* kind = e.kind == PeerEvent::Kind::kDiscovered ? "discovered"
                         : e.kind == PeerEvent::Kind::kRemoved  ? "removed"
                                                                : "dropped (lease expired)";
      logger_->debug("participant {}: {} ({} {})", kind, e.name, e.identity ? e.identity->role : "foreign",
                     e.identity ? std::to_string(e.identity->drone_id) : "-");
    });
    discovery_check_ = DiscoveryCheck(cfg_.dds.swarm_size, cfg_.dds.discovery_grace_s);
    discovery_thread_ = std::thread([this] { watch_discovery(); });
  }
}

void Container::watch_discovery() {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(discovery_mu_);
  while (!discovery_stop_) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto peers = discovery_.live_peers();
    const size_t known = peers.size();
    discovery_max_known_ = std::max(discovery_max_known_, known);
    if (known >= discovery_check_.expected_peers() && discovery_complete_at_s_ < 0.0) discovery_complete_at_s_ = t;
    const auto v = discovery_check_.update(t, known);
    if (v.level == DiscoveryCheck::Verdict::Level::kWarn) {
      // Who is known, by role, so the missing ones can be told apart (a tool, the simulator, drones).
      std::map<std::string, int> roles;
      for (const auto& [guid, id] : peers) ++roles[id.role];
      std::string known_roles;
      for (const auto& [role, n] : roles) known_roles += (known_roles.empty() ? "" : ", ") + std::to_string(n) + " " + role;
      logger_->warn("{} (known: {})", v.message, known_roles.empty() ? "none" : known_roles);
    }
    if (v.level == DiscoveryCheck::Verdict::Level::kInfo) logger_->info("{}", v.message);
    discovery_cv_.wait_for(lock, std::chrono::milliseconds(500), [this] { return discovery_stop_; });
  }
}

void Container::set_leader(bool leader, uint64_t term) {
  if (cfg_.settings.leader == "off" && leader) return;
  leader_ = leader;
  for (auto& c : components_)
    if (c->leader_only()) c->set_active(leader, term);
}

Component* Container::find(const std::string& name) const {
  for (auto& c : components_)
    if (c->name() == name) return c.get();
  return nullptr;
}

void Container::publish_status() {
  if (cfg_.dds.swarm_size > 0 || clock_.is_sim()) {
    // The container's own line: what its participant knows of the swarm (the
    // operator's `ros2 topic echo /swarm/status` shows an incomplete discovery
    // without reading logs) and its own faults (a simulated clock that went
    // backwards).
    swarmsight_msgs::msg::ComponentStatus s;
    s.header().stamp(to_msg_time(clock_.now()));
    s.header().frame_id(drone_ns(cfg_.drone_id));
    s.drone_id(cfg_.drone_id);
    s.component_name("container");
    s.active(true);
    size_t known = 0, expected = 0;
    bool incomplete = false;
    {
      std::lock_guard<std::mutex> l(discovery_mu_);
      known = discovery_.live_peers().size();
      expected = discovery_check_.expected_peers();
      incomplete = discovery_check_.incomplete();
    }
    StatusThrottle::Counters counters;
    if (cfg_.dds.swarm_size > 0)
      counters = {{"peers_known", known},
                  {"peers_expected", expected},
                  {"swarm_size", static_cast<uint64_t>(cfg_.dds.swarm_size)},
                  {"discovery_incomplete", incomplete ? 1u : 0u}};
    std::string summary;
    if (cfg_.dds.swarm_size > 0)
      summary = "knows " + std::to_string(known) + " of " + std::to_string(expected) + " peers" +
                (incomplete ? " (discovery incomplete)" : "");
    if (clock_.is_sim()) {
      counters.emplace_back("clock.backwards", clock_.sim_time_backwards());
      summary += std::string(summary.empty() ? "" : "; ") + "sim clock at " + std::to_string(clock_.now()) + " s";
    }
    if (status_throttle_.should_send("container", clock_.now(), true, counters)) {
      for (const auto& [k, v] : counters) {
        s.counter_names().push_back(k);
        s.counter_values().push_back(v);
      }
      s.summary(summary);
      status_writer_->write(&s);
    }
  }
  for (auto& c : components_) {
    const bool active = !c->leader_only() || c->active();
    StatusThrottle::Counters counters;
    for (const auto& [k, v] : c->drops().snapshot()) counters.emplace_back("drop." + k, v);
    for (auto& kv : c->counters()) counters.push_back(std::move(kv));
    for (auto& kv : c->matched_counts()) counters.push_back(std::move(kv));
    if (!status_throttle_.should_send(c->name(), clock_.now(), active, counters)) continue;
    swarmsight_msgs::msg::ComponentStatus s;
    s.header().stamp(to_msg_time(clock_.now()));
    s.header().frame_id(drone_ns(cfg_.drone_id));
    s.drone_id(cfg_.drone_id);
    s.component_name(c->name());
    s.active(active);
    for (const auto& [k, v] : counters) {
      s.counter_names().push_back(k);
      s.counter_values().push_back(v);
    }
    s.summary(c->summary());
    status_writer_->write(&s);
  }
}

namespace {
std::vector<eprosima::fastrtps::rtps::GUID_t> to_guids(const std::vector<EndpointGuid>& in) {
  std::vector<eprosima::fastrtps::rtps::GUID_t> out;
  out.reserve(in.size());
  for (const auto& g : in) out.push_back(to_rtps_guid(g));
  return out;
}
}  // namespace

void Container::publish_ros_discovery() {
  const std::string ns = cfg_.ros_namespace();
  std::vector<RosNodeEndpoints> nodes;
  RosNodeEndpoints self{ns, cfg_.settings.node_name, {}, {}};
  if (clock_reader_) self.readers.push_back(clock_reader_->guid());
  if (status_writer_) self.writers.push_back(status_writer_->guid());
  if (rosout_) self.writers.push_back(rosout_->writer_guid());
  if (parameter_events_) self.writers.push_back(parameter_events_->writer_guid());
  nodes.push_back(std::move(self));
  for (const auto& c : components_)
    nodes.push_back({ns, c->name(), to_guids(c->reader_guids()), to_guids(c->writer_guids())});
  // Service endpoints belong to their node (rmw lists a service's request reader and reply writer so).
  for (size_t k = 0; k < parameter_servers_.size() && k < nodes.size(); ++k) {
    for (const auto& g : parameter_servers_[k]->reader_guids()) nodes[k].readers.push_back(g);
    for (const auto& g : parameter_servers_[k]->writer_guids()) nodes[k].writers.push_back(g);
  }
  try {
    const RosDiscoveryLayout before = ros_discovery_layout_;
    if (ros_discovery_->update(make_participant_entities_info(participant_->guid(), nodes)) &&
        ros_discovery_->layout() != before) {
      ros_discovery_layout_ = ros_discovery_->layout();
      logger_->info("ros_discovery_info: GID layout {} (the ROS 2 participants on the domain use it)",
                    to_string(ros_discovery_layout_));
    }
    if (ros_discovery_->mixed() && !warned_mixed_layouts_) {
      warned_mixed_layouts_ = true;
      logger_->warn("ros_discovery_info: ROS 2 participants of both GID layouts (Humble and Jazzy) on this domain; "
                    "serving {}: the others list no swarmsight nodes (set container.ros_discovery_layout)",
                    to_string(ros_discovery_->layout()));
    }
  } catch (const std::exception& e) {
    logger_->warn("ros_discovery_info not published: {}", e.what());
  }
}

void Container::shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  if (discovery_thread_.joinable()) {
    {
      std::lock_guard<std::mutex> l(discovery_mu_);
      discovery_stop_ = true;
    }
    discovery_cv_.notify_all();
    discovery_thread_.join();
  }
  // Final words on the executors that own the components, so on_shutdown never
  // races a callback; then stop everything.
  if (started_) {
    for (auto& c : components_) {
      // Shared with the posted job, not on this stack: when the wait times
      // out (a busy executor on a loaded host) the job may still run later
      // and must not touch a dead frame (it used to signal the next
      // component's wait through the reused stack slot).
      struct Done {
        std::mutex mu;
        std::condition_variable cv;
        bool done = false;
      };
      auto d = std::make_shared<Done>();
      Executor& ex = c->context().executor ? *c->context().executor : *main_executor_;
      Component* raw = c.get();
      Logger log = logger_;
      ex.post([d, raw, log] {
        try {
          raw->on_shutdown();
        } catch (const std::exception& e) {
          log->error("component '{}' on_shutdown threw: {}", raw->name(), e.what());
        }
        std::lock_guard<std::mutex> l(d->mu);
        d->done = true;
        d->cv.notify_all();
      });
      std::unique_lock<std::mutex> l(d->mu);
      if (!d->cv.wait_for(l, std::chrono::milliseconds(500), [&] { return d->done; }))
        logger_->warn("component '{}': on_shutdown not run within 0.5 s (executor busy); stopping anyway", raw->name());
    }
  }
  for (auto& c : components_) c->close_ports();
  main_executor_->stop();
  for (auto& e : dedicated_executors_) e->stop();
  parameter_servers_.clear();
  // What each component saw, on stdout for people and launchers ("summary <drone> <component>: ...").
  if (cfg_.dds.swarm_size > 0)  // the watch thread has been joined above
    std::printf("summary drone_%u container: %s\n", cfg_.drone_id,
                discovery_summary(discovery_max_known_, discovery_check_.expected_peers(), discovery_complete_at_s_)
                    .c_str());
  for (auto& c : components_) {
    const std::string s = c->summary();
    if (!s.empty()) std::printf("summary drone_%u %s: %s\n", cfg_.drone_id, c->name().c_str(), s.c_str());
    const auto drops = c->drops().snapshot();
    if (!drops.empty()) {
      std::string d;
      for (const auto& [k, v] : drops) d += (d.empty() ? "" : ", ") + k + "=" + std::to_string(v);
      std::printf("summary drone_%u %s: dropped %s\n", cfg_.drone_id, c->name().c_str(), d.c_str());
    }
  }
  std::fflush(stdout);
  if (rosout_) rosout_->detach_all();
  // Discovery events keep coming while peers leave; a component's callback
  // must not run once it is destroyed (it aborted a container at stop with
  // std::system_error from a destroyed mutex, under 50% loss).
  discovery_.close();
  components_.clear();
  if (clock_reader_) {
    clock_reader_->set_listener(nullptr);
    subscriber_->delete_datareader(clock_reader_);
  }
  if (status_writer_) publisher_->delete_datawriter(status_writer_);
  ros_discovery_.reset();
  rosout_.reset();
  parameter_events_.reset();
  topics_.reset();
  if (participant_) {
    // A participant that cannot be deleted (an entity left in it) would live
    // on, with its threads, into the static destructors at exit: say so.
    const auto rc_pub = participant_->delete_publisher(publisher_);
    const auto rc_sub = participant_->delete_subscriber(subscriber_);
    participant_->set_listener(nullptr);
    discovery_listener_.stop_lease_checks();  // the Fast DDS 2.9.1 race at stop (discovery_listener.hpp)
    const auto rc = dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    if (rc != ReturnCode_t::RETCODE_OK || rc_pub != ReturnCode_t::RETCODE_OK || rc_sub != ReturnCode_t::RETCODE_OK)
      logger_->error(
          "DDS participant not deleted cleanly (publisher {}, subscriber {}, participant {}): an entity "
          "is left in it",
          rc_pub(), rc_sub(), rc());
    participant_ = nullptr;
  }
}

}  // namespace swarmsight::runtime
