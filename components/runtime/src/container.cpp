#include "swarmsight/runtime/container.hpp"

#include <cstdio>
#include <fstream>
#include <set>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "swarmsight/runtime/registry.hpp"
#include "swarmsight/runtime/ros_discovery.hpp"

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
      if (n["params"]) s.params = n["params"];  // assigning a missing (invalid) node would throw
      if (!names.insert(s.name).second)
        throw params::ParamError(where + ": duplicate component name '" + s.name + "' (set 'name:' to tell them apart)");
      c.components.push_back(std::move(s));
    }
  }
  return c;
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

// ---------------------------------------------------------------------------
// Container
// ---------------------------------------------------------------------------

class Container::ClockListener : public dds::DataReaderListener {
 public:
  explicit ClockListener(Clock& c) : clock_(c) {}
  void on_data_available(dds::DataReader* r) override {
    rosgraph_msgs::msg::Clock m;
    dds::SampleInfo si;
    while (r->take_next_sample(&m, &si) == ReturnCode_t::RETCODE_OK)
      if (si.valid_data) clock_.set_sim_time(from_msg_time(m.clock()));
  }

 private:
  Clock& clock_;
};

Container::Container(ContainerConfig cfg)
    : cfg_(std::move(cfg)), clock_(cfg_.settings.use_sim_time ? Clock::Source::kSim : Clock::Source::kSystem) {
  logger_ = make_logger(drone_ns(cfg_.drone_id) + ".container", cfg_.settings.log_level);
  ParticipantIdentity id{cfg_.drone_id, cfg_.settings.can_lead, cfg_.settings.role};
  participant_ = create_participant(cfg_.dds, drone_ns(cfg_.drone_id), id, &discovery_);
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw std::runtime_error("cannot create DDS publisher/subscriber");
  topics_ = std::make_unique<TopicCache>(participant_);
  main_executor_ = std::make_unique<Executor>(drone_ns(cfg_.drone_id) + ".main", clock_);
  main_executor_->on_callback_error([this](const std::string& e) { logger_->error("callback threw: {}", e); });

  if (clock_.is_sim()) {
    dds::TypeSupport type(new msgs::Traits<rosgraph_msgs::msg::Clock>::PubSubType());
    auto* topic = topics_->get(dds_topic_name(topics::kClock), type);
    clock_listener_ = std::make_unique<ClockListener>(clock_);
    clock_reader_ = subscriber_->create_datareader(topic, reader_qos(QosPreset::kClock, cfg_.dds.qos_tuning()),
                                                   clock_listener_.get(), dds::StatusMask::data_available());
    if (!clock_reader_) throw std::runtime_error("cannot subscribe to /clock");
  }
  if (cfg_.settings.status_period_s > 0.0) {
    dds::TypeSupport type(new msgs::Traits<swarmsight_msgs::msg::ComponentStatus>::PubSubType());
    auto* topic = topics_->get(dds_topic_name(topics::kStatus), type);
    status_writer_ = publisher_->create_datawriter(topic, writer_qos(QosPreset::kStatus, cfg_.dds.qos_tuning()));
  }
  if (cfg_.settings.ros_discovery_info)
    ros_discovery_ = std::make_unique<RosDiscoveryPublisher>(
        publisher_, *topics_, ros_discovery_layout_from_string(cfg_.settings.ros_discovery_layout));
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
      ctx.can_lead = cfg_.settings.can_lead;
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
  for (auto& c : components_) {
    swarmsight_msgs::msg::ComponentStatus s;
    s.header().stamp(to_msg_time(clock_.now()));
    s.header().frame_id(drone_ns(cfg_.drone_id));
    s.drone_id(cfg_.drone_id);
    s.component_name(c->name());
    s.active(!c->leader_only() || c->active());
    for (const auto& [k, v] : c->drops().snapshot()) {
      s.counter_names().push_back("drop." + k);
      s.counter_values().push_back(v);
    }
    for (const auto& [k, v] : c->counters()) {
      s.counter_names().push_back(k);
      s.counter_values().push_back(v);
    }
    for (const auto& [k, v] : c->matched_counts()) {
      s.counter_names().push_back(k);
      s.counter_values().push_back(v);
    }
    s.summary(c->summary());
    status_writer_->write(&s);
  }
}

void Container::publish_ros_discovery() {
  const std::string ns = "/" + drone_ns(cfg_.drone_id);
  std::vector<RosNodeEndpoints> nodes;
  RosNodeEndpoints self{ns, "container", {}, {}};
  if (clock_reader_) self.readers.push_back(clock_reader_->guid());
  if (status_writer_) self.writers.push_back(status_writer_->guid());
  nodes.push_back(std::move(self));
  for (const auto& c : components_) nodes.push_back({ns, c->name(), c->reader_guids(), c->writer_guids()});
  try {
    ros_discovery_->update(make_participant_entities_info(participant_->guid(), nodes));
  } catch (const std::exception& e) {
    logger_->warn("ros_discovery_info not published: {}", e.what());
  }
}

void Container::shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  // Final words on the executors that own the components, so on_shutdown never
  // races a callback; then stop everything.
  if (started_) {
    for (auto& c : components_) {
      std::mutex mu;
      std::condition_variable cv;
      bool done = false;
      Executor& ex = c->context().executor ? *c->context().executor : *main_executor_;
      Component* raw = c.get();
      ex.post([&, raw] {
        try {
          raw->on_shutdown();
        } catch (const std::exception& e) {
          logger_->error("component '{}' on_shutdown threw: {}", raw->name(), e.what());
        }
        std::lock_guard<std::mutex> l(mu);
        done = true;
        cv.notify_all();
      });
      std::unique_lock<std::mutex> l(mu);
      cv.wait_for(l, std::chrono::milliseconds(500), [&] { return done; });
    }
  }
  for (auto& c : components_) c->close_ports();
  main_executor_->stop();
  for (auto& e : dedicated_executors_) e->stop();
  // What each component saw, on stdout for people and launchers ("summary <drone> <component>: ...").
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
  components_.clear();
  if (clock_reader_) {
    clock_reader_->set_listener(nullptr);
    subscriber_->delete_datareader(clock_reader_);
  }
  if (status_writer_) publisher_->delete_datawriter(status_writer_);
  ros_discovery_.reset();
  topics_.reset();
  if (participant_) {
    participant_->delete_publisher(publisher_);
    participant_->delete_subscriber(subscriber_);
    participant_->set_listener(nullptr);
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }
}

}  // namespace swarmsight::runtime
