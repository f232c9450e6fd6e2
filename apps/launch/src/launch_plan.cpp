#include "swarmsight/launch/launch_plan.hpp"

#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "swarmsight/common/net_address.hpp"
#include "swarmsight/execution/validity_checks.hpp"
#include "swarmsight/sim/world_sim_params.hpp"

namespace swarmsight::launch {
namespace {

// `seed_offset` gives the sim container its own loss sequence: the test
// transport seeds its RNG from loss_seed and the drone id, and the sim
// container runs as drone 0 like drone_0's container.
YAML::Node dds_section(const LaunchOptions& o, int seed_offset = 0) {
  YAML::Node d;
  d["domain_id"] = o.domain;
  d["transport"] = "udp";
  d["interfaces"].push_back("127.0.0.1");
  d["initial_peers"].push_back("127.0.0.1");
  if (o.dds_loss_percent > 0.0) {
    // --dds-loss: every participant drops that share of its outgoing
    // datagrams (discovery included), like a lossy radio between all of them.
    d["loss_percent"] = o.dds_loss_percent;
    d["loss_seed"] = o.dds_loss_seed + seed_offset;
  }
  if (o.dds_lease_s > 0.0) d["lease_duration_s"] = o.dds_lease_s;
  if (o.dds_announce_s > 0.0) d["announcement_period_s"] = o.dds_announce_s;
  if (!o.discovery_servers.empty()) {
    d["discovery"] = "client";
    for (const auto& s : o.discovery_servers) d["discovery_servers"].push_back(s);
  }
  return d;
}

/// A container that is not a drone (simulator, cameras, tools): never leads,
/// publishes no status, has its own loss sequence (`seed_offset`). Its nodes
/// live in their own ROS namespace (`ns`, the container node `node_name`), so
/// `ros2 node list` shows /sim/world, /sim/camera_<i>, /tools/viz, ... and no
/// two containers announce the same node (all of them run as "drone 0").
YAML::Node support_container(const LaunchOptions& o, bool use_sim_time, const char* role, int seed_offset,
                             const char* ns, const char* node_name) {
  YAML::Node root;
  root["container"]["node_namespace"] = ns;
  root["container"]["node_name"] = node_name;
  root["container"]["log_level"] = "info";
  root["container"]["use_sim_time"] = use_sim_time;
  root["container"]["leader"] = "off";
  root["container"]["can_lead"] = false;
  root["container"]["status_period_s"] = 0.0;
  root["container"]["role"] = role;
  if (!o.parameter_services) root["container"]["parameter_services"] = false;
  root["dds"] = dds_section(o, seed_offset);
  return root;
}

YAML::Node component(const std::string& name, const YAML::Node& params, const sim::Scenario& s,
                     bool dedicated_thread = false) {
  YAML::Node c;
  c["component"] = name;
  if (dedicated_thread) c["dedicated_thread"] = true;
  YAML::Node p = params.IsMap() ? YAML::Clone(params) : YAML::Node(YAML::NodeType::Map);
  // The scenario's `components: {name: {...}}` overrides or adds keys.
  if (s.components && s.components.IsMap() && s.components[name] && s.components[name].IsMap())
    for (const auto& kv : s.components[name]) p[kv.first.as<std::string>()] = YAML::Clone(kv.second);
  c["params"] = p;
  return c;
}

}  // namespace

bool scores_associations(const sim::Scenario& s, const std::string& mode, const LaunchOptions& o) {
  // Realistic geometric frames are anonymous (the leader associates them); rendered ones come from
  // drone_detector, whose boxes world_sim has no truth for.
  return mode != "vio" && o.perception == "geometric" && !s.header.ideal();
}

void check_mode(const std::string& mode) {
  if (mode != "vio" && mode != "passive" && mode != "active" && mode != "omni")
    throw std::invalid_argument("unknown mode '" + mode + "' (vio|passive|active|omni|all)");
}

std::vector<std::string> parse_discovery_servers(const std::string& list) {
  // getline drops a trailing empty entry ("a,"): empty entries are checked on the text.
  if (list.empty() || list.front() == ',' || list.back() == ',' || list.find(",,") != std::string::npos)
    throw std::invalid_argument("--discovery-servers: '" + list + "' has an empty entry (ip:port,ip:port,...)");
  std::vector<std::string> out;
  std::stringstream ss(list);
  for (std::string e; std::getline(ss, e, ',');) {
    const std::string why = common::ipv4_port_error(e);
    if (!why.empty()) throw std::invalid_argument("--discovery-servers: '" + e + "' is not ip:port (" + why + ")");
    out.push_back(e);
  }
  return out;
}

double launch_wall_budget_s(const sim::Scenario& s, const std::string& mode, const LaunchOptions& o) {
  const double flight_s = s.header.duration_s > 0.0 ? s.header.duration_s : (s.flight.distance / s.flight.speed) + 10.0;
  double start_s = sim::WorldSimParams{}.start_timeout_s;
  const YAML::Node cfg = sim_container_config(s, mode, o, "");
  for (const auto& c : cfg["components"])
    if (c["component"].as<std::string>() == "world_sim" && c["params"]["start_timeout_s"])
      start_s = c["params"]["start_timeout_s"].as<double>();
  return 3.0 * flight_s / o.speed + start_s + 10.0;
}

sim::Scenario load_effective_scenario(const LaunchOptions& o) {
  sim::Scenario s = sim::load_scenario_file(o.scenario_path);
  if (o.seed >= 0) s.header.seed = o.seed;
  if (o.duration_s > 0.0) s.header.duration_s = o.duration_s;
  if (o.distance > 0.0) s.flight.distance = o.distance;
  if (!o.fidelity.empty()) s.header.fidelity = o.fidelity;
  return s;
}

YAML::Node sim_container_config(const sim::Scenario& s, const std::string& mode, const LaunchOptions& o,
                                const std::string& result_path) {
  check_mode(mode);
  // System clock: the simulator is the clock.
  YAML::Node root = support_container(o, false, "sim", kSimLossSeedOffset, "/sim", "world_container");
  // Only the drone containers' outputs count for the report (docs/reliability.md, "Hostile peer").
  root["container"]["bind_senders"] = true;
  YAML::Node p;
  p["scenario"] = o.scenario_path;
  p["seed"] = o.seed;
  p["duration_s"] = o.duration_s;
  p["distance"] = o.distance;
  p["mode"] = mode;
  p["detections"] = o.perception;
  p["speed"] = o.speed;
  p["result"] = result_path;
  p["progress_period_s"] = o.progress_period_s;
  p["obstacle_range"] = o.obstacle_range;
  if (!o.fidelity.empty()) p["fidelity"] = o.fidelity;
  if (o.vio == "px4") p["vio_output"] = "px4";
  if (scores_associations(s, mode, o)) p["score_associations"] = true;
  // With loss the drones' last ComponentStatus (best effort: the planners'
  // timeouts and drift_estimator's count for the report) may be dropped: a
  // longer drain gives each drone a few more.
  if (o.dds_loss_percent > 0.0) p["drain_s"] = 4.0;
  YAML::Node ws = component("world_sim", p, s, true);
  ws["name"] = "world";  // node /sim/world
  root["components"].push_back(ws);
  return root;
}

std::optional<YAML::Node> cameras_container_config(const sim::Scenario& s, const std::string& mode, const LaunchOptions& o) {
  check_mode(mode);
  if (o.perception != "rendered" || mode == "vio") return std::nullopt;
  // camera_sim renders at rate_hz of its container's clock: sim time, so the
  // frame rate in sim time does not depend on --speed (the world_sim
  // container cannot follow /clock: it publishes it).
  YAML::Node root = support_container(o, true, "sim", 2 * kSimLossSeedOffset, "/sim", "camera_container");
  for (int i = 0; i < s.drones(); ++i) {
    YAML::Node c;
    c["drone"] = i;
    c["scenario"] = o.scenario_path;
    if (o.seed > 0) c["seed"] = o.seed;
    // The camera sees as far as the simulator's obstacle rays reach: the
    // mapper clears its no-return pixels that far, and the executor's safety
    // check needs ~5 m of known free space ahead (a 3 s turn plus 1.5 s hold
    // at 1 m/s) beyond the ~0.5 m the depth map lags.
    c["max_depth"] = o.obstacle_range;
    YAML::Node spec = component("camera_sim", c, s);
    spec["name"] = "camera_" + std::to_string(i);  // node /sim/camera_<i>
    root["components"].push_back(spec);
  }
  return root;
}

std::optional<YAML::Node> viz_container_config(const sim::Scenario& s, const std::string& mode, const LaunchOptions& o) {
  check_mode(mode);
  if (!o.viz && o.foxglove_port < 0) return std::nullopt;
  // Sim time: viz_bridge ages the drones' states (stamped in sim time) on its clock.
  YAML::Node root = support_container(o, true, "tool", 3 * kSimLossSeedOffset, "/tools", "viz_container");
  YAML::Node vb = component("viz_bridge", YAML::Node(YAML::NodeType::Map), s);
  vb["name"] = "viz";  // node /tools/viz
  root["components"].push_back(vb);
  if (o.foxglove_port >= 0) {
    YAML::Node fp;
    fp["port"] = o.foxglove_port;
    fp["drones"] = s.drones();  // every drone's corrected /drone_<i>/odometry
    YAML::Node fb = component("foxglove_bridge", fp, s);
    fb["name"] = "foxglove";  // node /tools/foxglove
    root["components"].push_back(fb);
  }
  return root;
}

YAML::Node drone_container_config(const sim::Scenario& s, const std::string& mode, const LaunchOptions& o) {
  check_mode(mode);
  const auto& det = s.detection;
  YAML::Node root;
  root["container"]["log_level"] = "info";
  root["container"]["use_sim_time"] = true;
  root["container"]["leader"] = mode == "vio" ? "off" : "election";
  root["container"]["status_period_s"] = 1.0;  // sim seconds: world_sim reads drift_estimator's counters
  // On news at once, else every 5 s: what a radio would carry (issue 18); world_sim waits for the final tallies.
  root["container"]["status_heartbeat_s"] = 5.0;
  root["container"]["role"] = "drone";
  if (!o.parameter_services) root["container"]["parameter_services"] = false;
  // A drone's states, leader announcements, drift, snapshots, tasks and
  // statuses count only from that drone's container (docs/security.md).
  root["container"]["bind_senders"] = true;
  root["dds"] = dds_section(o);
  YAML::Node comps = root["components"];
  if (o.vio == "px4") {
    // world_sim is this drone's PX4 (UXRCE_DDS_NS = drone_<id>), stamping in
    // sim time: the bridge's clock is synced, not measured.
    YAML::Node pb;
    pb["odometry_topic"] = "~/fmu/out/vehicle_odometry";
    pb["status_topic"] = "~/fmu/out/vehicle_status_v1";
    pb["setpoint_topic"] = "~/fmu/in/trajectory_setpoint";
    pb["offboard_mode_topic"] = "~/fmu/in/offboard_control_mode";
    pb["clock"] = "synced";
    pb["omega"] = s.flight.max_yaw_rate;
    comps.push_back(component("px4_bridge", pb, s));
  }
  YAML::Node sp;
  sp["rate_hz"] = 20.0;
  comps.push_back(component("state_publisher", sp, s));
  if (mode == "vio") return root;
  YAML::Node le;
  // world_sim starts the clock only when every drone is up, so the election
  // needs little sim time to see them all.
  le["startup_grace_s"] = 0.2;
  comps.push_back(component("leader_election", le, s));
  YAML::Node de(YAML::NodeType::Map);
  // The filter is told the simulated VIO's white position noise (and that the
  // simulated attitude has none), as simulate's closed loop tells it: the same
  // filter in both, so launch and simulate compare.
  for (const double sigma : s.vio.position_noise) de["vio_position_noise"].push_back(sigma);
  de["vio_position_noise"].SetStyle(YAML::EmitterStyle::Flow);
  de["vio_attitude_noise"] = 0.0;
  // The leader's associations go to world_sim, which knows the truth of each frame.
  if (scores_associations(s, mode, o)) de["publish_associations"] = true;
  comps.push_back(component("drift_estimator", de, s));
  YAML::Node lc;
  lc["max_rate_hz"] = 50.0;
  // /tf_static's camera mount = the simulated camera's (a scenario may move it).
  if (s.components && s.components.IsMap() && s.components["camera_sim"] && s.components["camera_sim"].IsMap() &&
      s.components["camera_sim"]["p_BC"])
    lc["p_BC"] = YAML::Clone(s.components["camera_sim"]["p_BC"]);
  comps.push_back(component("localization_corrector", lc, s));
  if (o.perception == "rendered") {
    YAML::Node dd(YAML::NodeType::Map);
    if (o.detector != "classical") dd["backend"] = o.detector;
    comps.push_back(component("drone_detector", dd, s));
  }
  if (mode != "active") return root;
  YAML::Node yp;
  yp["sensing_range"] = det.range;
  yp["horizontal_fov"] = det.fov_horizontal;
  yp["omega"] = s.flight.max_yaw_rate;
  comps.push_back(component("yaw_planner", yp, s));
  YAML::Node lm;
  lm["resolution"] = 0.3;  // as closed_loop's known map
  // Geometric realistic: the simulator sends the drone's own camera view to
  // realism.map_range (no-return rays end beyond it and only clear), as simulate maps.
  const bool own_camera = o.perception == "geometric" && !s.header.ideal();
  lm["max_range"] = own_camera ? s.realism.map_range : o.obstacle_range;
  // Rendered perception maps from the camera's depth images (drones masked by
  // their detections); geometric from the simulator's obstacle rays.
  lm["input"] = o.perception == "rendered" ? "depth" : "cloud";
  // camera_sim writes depth 0 where nothing lies within its max_depth
  // (open sky, the lane ahead): free space up to that range.
  if (o.perception == "rendered") lm["no_return_free_range"] = o.obstacle_range;
  comps.push_back(component("local_mapper", lm, s));
  YAML::Node ex;
  ex["omega"] = s.flight.max_yaw_rate;
  ex["a_max"] = s.flight.max_accel;
  ex["max_range"] = det.range + 1.0;
  // As simulate: a map the drone's own camera builds is not blind while the
  // path ahead stays in view (docs/algorithms_planner.md, "Forward view").
  if (own_camera)
    ex["forward_view_half_angle"] =
        execution::own_camera_forward_view(det.fov_horizontal, execution::ExecutorParams{}.safety_radius,
                                           lm["resolution"].as<double>(), s.realism.map_range);
  comps.push_back(component("observation_executor", ex, s));
  return root;
}

int launch_participants(const sim::Scenario& s, const std::string& mode, const LaunchOptions& o) {
  // foxglove_bridge reads on a participant of its own (raw-CDR type supports).
  return s.drones() + 1 + (cameras_container_config(s, mode, o) ? 1 : 0) + (viz_container_config(s, mode, o) ? 1 : 0) +
         (o.foxglove_port >= 0 ? 1 : 0);
}

std::vector<std::string> component_names(const YAML::Node& cfg) {
  std::vector<std::string> out;
  for (const auto& c : cfg["components"]) out.push_back(c["component"].as<std::string>());
  return out;
}

std::string to_yaml_text(const YAML::Node& node, const std::string& comment) {
  std::ostringstream s;
  std::istringstream c(comment);
  for (std::string line; std::getline(c, line);) s << "# " << line << "\n";
  s << YAML::Dump(node) << "\n";
  return s.str();
}

namespace {
std::optional<int> env_domain(const char* name) {
  const char* e = std::getenv(name);
  if (!e) return std::nullopt;
  char* end = nullptr;
  const long d = std::strtol(e, &end, 10);
  if (end != e && *end == '\0' && d >= 0 && d <= 232) return static_cast<int>(d);
  return std::nullopt;
}
}  // namespace

int default_domain(long pid) {
  if (const auto d = env_domain("SWARMSIGHT_DOMAIN_ID")) return *d;
  if (const auto d = env_domain("ROS_DOMAIN_ID")) return *d;
  return 1 + static_cast<int>(pid % 232);
}

std::string default_domain_source() {
  if (env_domain("SWARMSIGHT_DOMAIN_ID")) return "SWARMSIGHT_DOMAIN_ID";
  if (env_domain("ROS_DOMAIN_ID")) return "ROS_DOMAIN_ID";
  return "pid";
}

std::string watch_command(int domain, const std::string& mode) {
  return "ROS_DOMAIN_ID=" + std::to_string(domain) + " ros2 topic echo " +
         (mode == "vio" ? "/drone_0/vio/odometry" : "/drone_0/odometry");
}

std::vector<std::string> container_args(int id, const std::string& config_path, int swarm_size, int nice) {
  std::vector<std::string> args{"container", "--drone-id",   std::to_string(id),        "--config",
                                config_path, "--swarm-size", std::to_string(swarm_size)};
  if (nice > 0) args.insert(args.end(), {"--nice", std::to_string(nice)});
  return args;
}

std::vector<std::string> drone_container_args(int id, const std::string& config_path, int swarm_size,
                                              const LaunchOptions& options) {
  return container_args(id, config_path, swarm_size, options.drone_nice);
}

}  // namespace swarmsight::launch
