#pragma once
// The pure part of `swarmsight launch` (no processes, no DDS): which container
// configs a run of one mode needs. One sim container (role sim, system clock,
// the world_sim component), with --perception rendered a camera container
// (role sim, sim time, one camera_sim per drone), and one container per drone
// (sim time, leader election) whose components depend on the mode, and with
// --viz a tool container with viz_bridge:
//
//   mode      drone components
//   vio       state_publisher                                     (no correction)
//   passive   + leader_election, drift_estimator, localization_corrector
//   active    + yaw_planner, local_mapper, observation_executor
//   (rendered perception adds drone_detector in passive/active, and
//   local_mapper maps from the depth images instead of the simulator's rays)
//
// Component parameters derive from the scenario exactly as
// apps/simulate does for `swarmsight simulate` (planner range, FoV
// and yaw rate; executor yaw rate, a_max, range + 1 m), and a scenario's
// `components: {<component>: {key: value}}` section overrides or adds keys.
// config/containers/sim.yaml and drone_sim.yaml are this generator's output
// for line4 in active mode (a test keeps them equal).
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "swarmsight/sim/scenario.hpp"

namespace swarmsight::launch {

struct LaunchOptions {
  std::string scenario_path;          ///< as given (the world_sim component loads it itself)
  std::int64_t seed = -1;             ///< -1 = the scenario's
  double speed = 4.0;                 ///< sim seconds per wall second
  double duration_s = 0.0;            ///< 0 = the scenario's duration_s
  double distance = 0.0;              ///< 0 = the scenario's flight.distance
  std::string fidelity;               ///< --fidelity: "" = the scenario's; realistic | ideal
  int domain = 0;                     ///< DDS domain of the run
  std::string perception = "geometric";  ///< geometric | rendered
  /// nav_msgs: world_sim publishes ~/vio/odometry; px4: world_sim plays a PX4 per
  /// drone (VehicleOdometry on /drone_<i>/fmu/out/...) and every drone container
  /// runs px4_bridge (issue 20).
  std::string vio = "nav_msgs";
  /// --detector: drone_detector's box backend with rendered perception:
  /// classical (depth components) | yolo (the shipped learned model).
  std::string detector = "classical";
  double progress_period_s = 10.0;    ///< [s] sim time between progress lines
  /// [m] obstacle rays of the simulator = local_mapper max_range (fidelity ideal;
  /// realistic: the drone's own camera to realism.map_range, as simulate).
  double obstacle_range = 8.0;
  /// --dds-loss [%]: the Fast DDS test transport drops this share of every
  /// container's outgoing UDP datagrams (DdsConfig::loss_percent); 0 = none.
  double dds_loss_percent = 0.0;
  int dds_loss_seed = 1;              ///< DdsConfig::loss_seed of the drone/camera containers
  /// --discovery-servers: every container is a Discovery Server client of
  /// these `ip:port`s (primary first; server k = `fast-discovery-server -i k`,
  /// docs/networking.md), which the user starts; empty = simple discovery.
  std::vector<std::string> discovery_servers;
  /// --dds-lease [s]: every container's participant lease
  /// (DdsConfig::lease_duration_s: how long a silent peer counts as alive,
  /// also how soon a dead one is noticed); 0 = the DdsConfig default (2 s).
  double dds_lease_s = 0.0;
  /// --dds-announce [s]: every container's participant announcement period
  /// (DdsConfig::announcement_period_s); 0 = the DdsConfig default (0.5 s).
  /// With simple discovery every participant sends one to every probed port
  /// per period: 101 x 108 every 0.5 s at swarm100.
  double dds_announce_s = 0.0;
  /// --drone-nice N: the drone containers run N nicer than the launcher
  /// (`container --nice`, every thread); the simulator, camera and viz
  /// containers keep the launcher's priority. On one shared host the simulator
  /// is the world: 100 drones at its priority starve it (swarm100,
  /// docs/benchmarks.md). 0 = all at the same priority.
  int drone_nice = 0;
  /// --no-parameter-services: every container of the run without the ROS 2
  /// parameter services and /parameter_events (`container.parameter_services:
  /// false`): 12 endpoints per node, ~108 per drone container, that every
  /// participant (or every discovery server) must carry; at 100 drones they
  /// are ~70% of the swarm's endpoints (docs/benchmarks.md, swarm100).
  bool parameter_services = true;
  bool viz = false;                   ///< --viz: a viz container (viz_bridge -> /swarm/markers for rviz2 / Foxglove)
  /// --foxglove [PORT]: the viz container (implied) also runs foxglove_bridge on
  /// ws://127.0.0.1:PORT (0 = a free port, logged in viz.log); -1 = off.
  int foxglove_port = -1;
};

/// The sim container's loss_seed is dds_loss_seed + this, the camera
/// container's + 2x this (each its own drop sequence).
constexpr int kSimLossSeedOffset = 1000;

/// "vio" | "passive" | "active" (throws std::invalid_argument otherwise).
void check_mode(const std::string& mode);

/// Whether the run scores the leader's associations against the truth: the
/// sim's world_sim score_associations and the drones' drift_estimator
/// publish_associations (realistic geometric frames, every mode but vio).
bool scores_associations(const sim::Scenario& scenario, const std::string& mode, const LaunchOptions& options);
/// "ip:port,ip:port" (IPv4, port 1..65535, primary first) -> the list;
/// throws std::invalid_argument naming the bad entry.
std::vector<std::string> parse_discovery_servers(const std::string& list);

/// The scenario as the run uses it (seed/duration/distance overrides applied).
/// Throws params::ParamError naming the file and key.
sim::Scenario load_effective_scenario(const LaunchOptions& options);

/// The sim container of one mode; `result_path` = where world_sim writes the mode report.
YAML::Node sim_container_config(const sim::Scenario& scenario, const std::string& mode, const LaunchOptions& options,
                                const std::string& result_path);
/// [s] wall time the launcher waits for a mode's result before it gives up:
/// the flight at the requested speed three times over, plus the simulator's
/// start budget (world_sim `start_timeout_s`, from the scenario's
/// `components:` section or its default 60 s) and 10 s. A swarm of 100 that
/// needs 20 min to become operational must not be given up after 11.
double launch_wall_budget_s(const sim::Scenario& scenario, const std::string& mode, const LaunchOptions& options);
/// The camera container (one camera_sim per drone, sim time) with
/// `--perception rendered` in passive/active; nullopt otherwise.
std::optional<YAML::Node> cameras_container_config(const sim::Scenario& scenario, const std::string& mode,
                                    const LaunchOptions& options);
/// With --viz: a tool container (sim time, no leader) running viz_bridge, so
/// rviz2 or Foxglove on the run's domain shows the swarm on /swarm/markers;
/// with --foxglove also foxglove_bridge (its own participant, one more in
/// launch_participants); nullopt otherwise.
std::optional<YAML::Node> viz_container_config(const sim::Scenario& scenario, const std::string& mode,
                                               const LaunchOptions& options);
/// The container of every drone in one mode (the drone id comes from --drone-id).
YAML::Node drone_container_config(const sim::Scenario& scenario, const std::string& mode,
                                  const LaunchOptions& options);

/// Participants of one mode's run (every container: sim, cameras, viz, one
/// per drone): what each container gets as `--swarm-size` (dds.swarm_size),
/// which sizes its unicast discovery probing and its discovery check.
int launch_participants(const sim::Scenario& scenario, const std::string& mode, const LaunchOptions& options);

/// Arguments after the executable of a `swarmsight container` as drone `id`
/// (0 for the sim, cameras and viz containers) with its config file, the
/// run's swarm size and, if `nice` > 0, `--nice`.
std::vector<std::string> container_args(int id, const std::string& config_path, int swarm_size, int nice = 0);

/// container_args of drone `id`'s container (`--nice` with --drone-nice).
std::vector<std::string> drone_container_args(int id, const std::string& config_path, int swarm_size,
                                              const LaunchOptions& options);

/// Registered component names of a container config, in order.
std::vector<std::string> component_names(const YAML::Node& container_config);

/// YAML text of a config with a header comment.
std::string to_yaml_text(const YAML::Node& node, const std::string& comment);

/// Domain for a run without --domain: $SWARMSIGHT_DOMAIN_ID if set and valid
/// (tests give every run its own), else $ROS_DOMAIN_ID if set and valid (the
/// domain the user's ROS 2 tools look at), else one derived from `pid` in
/// [1, 232] (parallel runs in one machine rarely collide).
int default_domain(long pid);
/// Where default_domain(pid) took its value from: "SWARMSIGHT_DOMAIN_ID",
/// "ROS_DOMAIN_ID" or "pid".
std::string default_domain_source();
/// The command a ROS 2 user runs to watch a run of `mode` on `domain`
/// ("ROS_DOMAIN_ID=N ros2 topic echo /drone_0/odometry"; the VIO in mode vio,
/// which has no corrected odometry).
std::string watch_command(int domain, const std::string& mode);

}  // namespace swarmsight::launch
