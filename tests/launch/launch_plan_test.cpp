// Unit tests of the launcher's pure parts: generated container configs (they
// must pass the container's own validation, carry the right components per
// mode and the scenario's parameters) and the lossless mode-report JSON.
#include "swarmsight/launch/launch_plan.hpp"

#include <cmath>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "swarmsight/perception/drone_detector_params.hpp"
#include "swarmsight/runtime/container.hpp"
#include "swarmsight/runtime/process_group.hpp"
#include "swarmsight/sim/mode_report_io.hpp"
#include "test_support.hpp"

namespace swarmsight::launch {
namespace {

using Names = std::vector<std::string>;

LaunchOptions line4_options() {
  LaunchOptions o;
  o.scenario_path = testing::source_dir() + "/config/scenarios/line4.yaml";
  o.domain = 7;
  return o;
}

TEST(LaunchPlan, DroneComponentsDependOnTheMode) {
  const LaunchOptions o = line4_options();
  const sim::Scenario s = load_effective_scenario(o);
  EXPECT_EQ(component_names(drone_container_config(s, "vio", o)), (Names{"state_publisher"}));
  EXPECT_EQ(component_names(drone_container_config(s, "passive", o)),
            (Names{"state_publisher", "leader_election", "drift_estimator", "localization_corrector"}));
  EXPECT_EQ(component_names(drone_container_config(s, "active", o)),
            (Names{"state_publisher", "leader_election", "drift_estimator", "localization_corrector", "yaw_planner",
                   "local_mapper", "observation_executor"}));
  LaunchOptions r = o;
  r.perception = "rendered";
  const auto names = component_names(drone_container_config(s, "passive", r));
  EXPECT_NE(std::find(names.begin(), names.end(), "drone_detector"), names.end());
  EXPECT_EQ(component_names(sim_container_config(s, "active", r, "x.json")), (Names{"world_sim"}));
  EXPECT_EQ(component_names(*cameras_container_config(s, "active", r)),
            (Names{"camera_sim", "camera_sim", "camera_sim", "camera_sim"}));
  EXPECT_FALSE(cameras_container_config(s, "active", o));  // geometric: no cameras
  EXPECT_FALSE(cameras_container_config(s, "vio", r));     // vio: nothing to see
  const auto cams = runtime::ContainerConfig::from_yaml(
      YAML::Load(to_yaml_text(*cameras_container_config(s, "passive", r), "x")), "cameras.yaml", 0);
  EXPECT_TRUE(cams.settings.use_sim_time);  // renders at rate_hz of SIM time
  EXPECT_EQ(cams.components[3].params["drone"].as<int>(), 3);
  EXPECT_EQ(cams.components[3].name, "camera_3");
  for (const auto& c : drone_container_config(s, "active", r)["components"])
    if (c["component"].as<std::string>() == "local_mapper") EXPECT_EQ(c["params"]["input"].as<std::string>(), "depth");
  EXPECT_EQ(component_names(sim_container_config(s, "active", o, "x.json")), (Names{"world_sim"}));
  EXPECT_THROW(drone_container_config(s, "fast", o), std::invalid_argument);
}

// Fidelity (issue 14): realistic (line4's) maps from the drone's own camera to
// realism.map_range; --fidelity ideal gives the ray fan's obstacle_range and
// reaches the simulator; omni flies the passive stack.
TEST(LaunchPlan, FidelitySetsTheMapRangeAndReachesTheSimulator) {
  auto mapper_range = [](const YAML::Node& cfg) {
    for (const auto& c : cfg["components"])
      if (c["component"].as<std::string>() == "local_mapper") return c["params"]["max_range"].as<double>();
    return -1.0;
  };
  LaunchOptions o = line4_options();
  const sim::Scenario s = load_effective_scenario(o);
  ASSERT_FALSE(s.header.ideal());
  EXPECT_DOUBLE_EQ(mapper_range(drone_container_config(s, "active", o)), s.realism.map_range);
  auto forward_view = [](const YAML::Node& cfg) {
    for (const auto& c : cfg["components"])
      if (c["component"].as<std::string>() == "observation_executor")
        return c["params"]["forward_view_half_angle"] ? c["params"]["forward_view_half_angle"].as<double>() : 0.0;
    return -1.0;
  };
  // Its own camera's map: turning is blind only past the forward view, as in simulate
  // (80° FoV, 0.25 m + one 0.3 m voxel at 5 m: 40° − 6.3°).
  EXPECT_NEAR(forward_view(drone_container_config(s, "active", o)),
              0.5 * s.detection.fov_horizontal - std::atan2(0.55, s.realism.map_range), 1e-12);
  EXPECT_GT(forward_view(drone_container_config(s, "active", o)), 0.5);
  EXPECT_FALSE(sim_container_config(s, "active", o, "r.json")["components"][0]["params"]["fidelity"])
      << "no override: the simulator reads the scenario's";
  o.fidelity = "ideal";
  const sim::Scenario si = load_effective_scenario(o);
  EXPECT_TRUE(si.header.ideal());
  EXPECT_DOUBLE_EQ(mapper_range(drone_container_config(si, "active", o)), o.obstacle_range);
  EXPECT_EQ(forward_view(drone_container_config(si, "active", o)), 0.0)
      << "ideal: the map is given, every turned second is blind";
  const auto simc = runtime::ContainerConfig::from_yaml(
      YAML::Load(to_yaml_text(sim_container_config(si, "active", o, "r.json"), "x")), "sim.yaml", 0);
  EXPECT_EQ(simc.components[0].params["fidelity"].as<std::string>(), "ideal");
  o.fidelity.clear();
  EXPECT_EQ(component_names(drone_container_config(s, "omni", o)),
            component_names(drone_container_config(s, "passive", o)));
  EXPECT_EQ(sim_container_config(s, "omni", o, "r.json")["components"][0]["params"]["mode"].as<std::string>(), "omni");
}

// Issue 14: the leader's associations of realistic geometric frames are scored
// by world_sim: both sides are switched on together, and only where world_sim
// knows the truth of each anonymous frame.
TEST(LaunchPlan, AssociationsAreScoredWhereTheSimulatorKnowsTheTruth) {
  auto publishes = [](const YAML::Node& cfg) {
    for (const auto& c : cfg["components"])
      if (c["component"].as<std::string>() == "drift_estimator")
        return c["params"]["publish_associations"] && c["params"]["publish_associations"].as<bool>();
    return false;
  };
  auto scores = [](const YAML::Node& cfg) {
    const YAML::Node p = cfg["components"][0]["params"];
    return p["score_associations"] && p["score_associations"].as<bool>();
  };
  LaunchOptions o = line4_options();
  const sim::Scenario s = load_effective_scenario(o);
  ASSERT_FALSE(s.header.ideal());
  for (const char* mode : {"passive", "active", "omni"}) {
    EXPECT_TRUE(publishes(drone_container_config(s, mode, o))) << mode;
    EXPECT_TRUE(scores(sim_container_config(s, mode, o, "r.json"))) << mode;
    EXPECT_TRUE(scores_associations(s, mode, o)) << mode;
  }
  EXPECT_FALSE(scores(sim_container_config(s, "vio", o, "r.json"))) << "vio: no leader";
  o.fidelity = "ideal";
  const sim::Scenario si = load_effective_scenario(o);
  EXPECT_FALSE(publishes(drone_container_config(si, "active", o))) << "ideal frames carry the true ids";
  EXPECT_FALSE(scores(sim_container_config(si, "active", o, "r.json")));
  o.fidelity.clear();
  o.perception = "rendered";
  EXPECT_FALSE(publishes(drone_container_config(s, "active", o))) << "rendered: no truth per detection here";
  EXPECT_FALSE(scores(sim_container_config(s, "active", o, "r.json")));
}

TEST(LaunchPlan, DetectorOptionSelectsTheDroneDetectorBackend) {
  LaunchOptions o = line4_options();
  o.perception = "rendered";
  const sim::Scenario s = load_effective_scenario(o);
  auto backend_of = [&](const LaunchOptions& opt) {
    for (const auto& c : drone_container_config(s, "active", opt)["components"])
      if (c["component"].as<std::string>() == "drone_detector")
        return c["params"]["backend"] ? c["params"]["backend"].as<std::string>() : std::string("(default)");
    return std::string("(none)");
  };
  EXPECT_EQ(backend_of(o), "(default)");  // classical: the component's default
  o.detector = "yolo";
  EXPECT_EQ(backend_of(o), "yolo");
  // The generated params pass the component's own validation.
  for (const auto& c : drone_container_config(s, "active", o)["components"])
    if (c["component"].as<std::string>() == "drone_detector")
      EXPECT_NO_THROW(params::load<perception::DroneDetectorComponentParams>(c["params"], "drone_detector"));
}

// ros2 node list of a launched run: every node once (the sim, camera and viz
// containers all run as drone 0, so without their own namespaces they would all
// announce /drone_0/container).
TEST(LaunchPlan, EveryContainerAnnouncesUniqueRosNodeNames) {
  LaunchOptions o = line4_options();
  o.perception = "rendered";
  o.viz = true;
  const sim::Scenario s = load_effective_scenario(o);
  std::vector<runtime::ContainerConfig> cfgs;
  cfgs.push_back(runtime::ContainerConfig::from_yaml(sim_container_config(s, "active", o, "x.json"), "sim.yaml", 0));
  cfgs.push_back(runtime::ContainerConfig::from_yaml(*cameras_container_config(s, "active", o), "cameras.yaml", 0));
  cfgs.push_back(runtime::ContainerConfig::from_yaml(*viz_container_config(s, "active", o), "viz.yaml", 0));
  for (uint32_t i = 0; i < 4; ++i)
    cfgs.push_back(runtime::ContainerConfig::from_yaml(drone_container_config(s, "active", o), "drone.yaml", i));
  std::set<std::string> nodes;
  size_t count = 0;
  for (const auto& c : cfgs) {
    nodes.insert(c.ros_namespace() + "/" + c.settings.node_name);
    ++count;
    for (const auto& comp : c.components) nodes.insert(c.ros_namespace() + "/" + comp.name), ++count;
  }
  EXPECT_EQ(nodes.size(), count);
  for (const char* n : {"/sim/world", "/sim/camera_0", "/sim/camera_3", "/tools/viz", "/sim/world_container",
                        "/sim/camera_container", "/tools/viz_container", "/drone_0/container",
                        "/drone_3/drift_estimator"})
    EXPECT_TRUE(nodes.count(n)) << n;
}

// /tf_static's camera mount is the simulated camera's: a scenario that moves
// camera_sim's p_BC moves the corrector's too.
TEST(LaunchPlan, CorrectorCameraMountFollowsTheScenariosCamera) {
  const LaunchOptions o = line4_options();
  sim::Scenario s = load_effective_scenario(o);
  auto corrector_params = [&] {
    for (const auto& c : drone_container_config(s, "passive", o)["components"])
      if (c["component"].as<std::string>() == "localization_corrector") return YAML::Clone(c["params"]);
    return YAML::Node();
  };
  EXPECT_FALSE(corrector_params()["p_BC"]);  // the default mount on both sides
  s.components = YAML::Load("{camera_sim: {p_BC: [0.1, 0.0, -0.03]}}");
  const YAML::Node p = corrector_params();
  ASSERT_TRUE(p["p_BC"]) << YAML::Dump(p);
  EXPECT_EQ(p["p_BC"].as<std::vector<double>>(), (std::vector<double>{0.1, 0.0, -0.03}));
}

TEST(LaunchPlan, VizContainerOnlyWithTheFlag) {
  LaunchOptions o = line4_options();
  const sim::Scenario s = load_effective_scenario(o);
  for (const char* mode : {"vio", "passive", "active"}) EXPECT_FALSE(viz_container_config(s, mode, o)) << mode;
  o.viz = true;
  o.dds_loss_percent = 10.0;
  for (const char* mode : {"vio", "passive", "active"}) {
    const auto node = viz_container_config(s, mode, o);
    ASSERT_TRUE(node) << mode;
    EXPECT_EQ(component_names(*node), (Names{"viz_bridge"}));
    const auto c = runtime::ContainerConfig::from_yaml(YAML::Load(to_yaml_text(*node, "x")), "viz.yaml", 0);
    EXPECT_TRUE(c.settings.use_sim_time);  // ages the sim-time states on sim time
    EXPECT_EQ(c.settings.role, "tool");    // never elected
    EXPECT_EQ(c.settings.leader, "off");
    EXPECT_EQ(c.dds.domain_id, 7u);
    EXPECT_DOUBLE_EQ(c.dds.loss_percent, 10.0);
    EXPECT_EQ(c.dds.loss_seed, 1 + 3 * kSimLossSeedOffset);
  }
}

TEST(LaunchPlan, FoxgloveAddsTheBridgeToTheVizContainerAndAParticipant) {
  LaunchOptions o = line4_options();
  const sim::Scenario s = load_effective_scenario(o);
  const int without = launch_participants(s, "active", o);
  o.foxglove_port = 9001;  // --foxglove 9001, without --viz
  const auto node = viz_container_config(s, "active", o);
  ASSERT_TRUE(node);
  EXPECT_EQ(component_names(*node), (Names{"viz_bridge", "foxglove_bridge"}));
  const YAML::Node fb = (*node)["components"][1];
  EXPECT_EQ(fb["params"]["port"].as<int>(), 9001);
  EXPECT_EQ(fb["params"]["drones"].as<int>(), s.drones());
  EXPECT_EQ(fb["name"].as<std::string>(), "foxglove");
  // The viz container (+1) and the bridge's own participant (+1).
  EXPECT_EQ(launch_participants(s, "active", o), without + 2);
}

TEST(LaunchPlan, ConfigsPassTheContainersValidation) {
  const LaunchOptions o = line4_options();
  const sim::Scenario s = load_effective_scenario(o);
  for (const char* mode : {"vio", "passive", "active"}) {
    // Through the YAML text, as the container reads it.
    const auto drone = runtime::ContainerConfig::from_yaml(
        YAML::Load(to_yaml_text(drone_container_config(s, mode, o), "x")), "drone.yaml", 2);
    EXPECT_TRUE(drone.settings.use_sim_time);
    EXPECT_EQ(drone.settings.role, "drone");
    EXPECT_EQ(drone.dds.domain_id, 7u);
    EXPECT_EQ(drone.settings.leader, std::string(mode) == "vio" ? "off" : "election");
    const auto simc = runtime::ContainerConfig::from_yaml(
        YAML::Load(to_yaml_text(sim_container_config(s, mode, o, "r.json"), "x")), "sim.yaml", 0);
    EXPECT_FALSE(simc.settings.use_sim_time);
    EXPECT_EQ(simc.settings.role, "sim");
    ASSERT_EQ(simc.components.size(), 1u);
    EXPECT_EQ(simc.components[0].params["mode"].as<std::string>(), mode);
    EXPECT_EQ(simc.components[0].params["result"].as<std::string>(), "r.json");
  }
}

// --vio px4 (issue 20): the simulator plays a PX4 per drone and every drone
// container, whatever the mode, runs px4_bridge on that drone's PX4 topics.
TEST(LaunchPlan, VioPx4PutsPx4BridgeInEveryDroneContainer) {
  LaunchOptions o = line4_options();
  o.vio = "px4";
  const sim::Scenario s = load_effective_scenario(o);
  for (const char* mode : {"vio", "passive", "active"}) {
    const YAML::Node d = drone_container_config(s, mode, o);
    ASSERT_EQ(component_names(d).front(), "px4_bridge") << mode;
    const YAML::Node p = d["components"][0]["params"];
    EXPECT_EQ(p["odometry_topic"].as<std::string>(), "~/fmu/out/vehicle_odometry");
    EXPECT_EQ(p["status_topic"].as<std::string>(), "~/fmu/out/vehicle_status_v1");
    EXPECT_EQ(p["clock"].as<std::string>(), "synced");  // the simulated PX4 stamps in sim time
    EXPECT_DOUBLE_EQ(p["omega"].as<double>(), s.flight.max_yaw_rate);
    const auto parsed = runtime::ContainerConfig::from_yaml(YAML::Load(to_yaml_text(d, "x")), "drone.yaml", 2);
    EXPECT_EQ(parsed.components.size(), component_names(drone_container_config(s, mode, line4_options())).size() + 1);
    EXPECT_EQ(sim_container_config(s, mode, o, "r.json")["components"][0]["params"]["vio_output"].as<std::string>(),
              "px4");
  }
  EXPECT_FALSE(sim_container_config(s, "active", line4_options(), "r.json")["components"][0]["params"]["vio_output"]);
}

TEST(LaunchPlan, DdsLossGoesIntoEveryContainer) {
  LaunchOptions o = line4_options();
  o.perception = "rendered";
  const sim::Scenario s = load_effective_scenario(o);
  // No loss: no loss keys at all (the checked-in templates stay as they are).
  EXPECT_FALSE(drone_container_config(s, "active", o)["dds"]["loss_percent"]);
  EXPECT_FALSE(sim_container_config(s, "active", o, "r.json")["dds"]["loss_percent"]);
  o.dds_loss_percent = 30.0;
  o.dds_loss_seed = 5;
  for (const char* mode : {"vio", "passive", "active"}) {
    // Through the YAML text and the container's own validation, as it reads them.
    const auto load = [](const YAML::Node& n, const char* file, int id) {
      return runtime::ContainerConfig::from_yaml(YAML::Load(to_yaml_text(n, "x")), file, id);
    };
    const auto drone = load(drone_container_config(s, mode, o), "drone.yaml", 2);
    const auto simc = load(sim_container_config(s, mode, o, "r.json"), "sim.yaml", 0);
    EXPECT_DOUBLE_EQ(drone.dds.loss_percent, 30.0) << mode;
    EXPECT_DOUBLE_EQ(simc.dds.loss_percent, 30.0) << mode;
    EXPECT_EQ(drone.dds.loss_seed, 5) << mode;
    // The sim runs as drone 0 like drone_0: its own drop sequence.
    EXPECT_EQ(simc.dds.loss_seed, 5 + kSimLossSeedOffset) << mode;
    EXPECT_EQ(drone.dds.interfaces, std::vector<std::string>{"127.0.0.1"});  // still loopback only
    if (const auto cams = cameras_container_config(s, mode, o)) {
      const auto c = load(*cams, "cameras.yaml", 0);
      EXPECT_DOUBLE_EQ(c.dds.loss_percent, 30.0) << mode;
      EXPECT_EQ(c.dds.loss_seed, 5 + 2 * kSimLossSeedOffset) << mode;
    }
  }
}

// --discovery-servers (issue 18): every container of the run is a client of
// the same servers, primary first; without the option nothing changes.
TEST(LaunchPlan, DiscoveryServersMakeEveryContainerAClientOfThemInOrder) {
  LaunchOptions o = line4_options();
  o.perception = "rendered";
  o.viz = true;
  const sim::Scenario s = load_effective_scenario(o);
  EXPECT_FALSE(drone_container_config(s, "active", o)["dds"]["discovery"]);
  o.discovery_servers = parse_discovery_servers("127.0.0.1:24811,127.0.0.1:24812");
  const std::vector<std::string> want{"127.0.0.1:24811", "127.0.0.1:24812"};
  const auto load = [](const YAML::Node& n, const char* file, int id) {
    return runtime::ContainerConfig::from_yaml(YAML::Load(to_yaml_text(n, "x")), file, id);
  };
  for (const auto& c : {load(drone_container_config(s, "active", o), "drone.yaml", 2),
                        load(sim_container_config(s, "active", o, "r.json"), "sim.yaml", 0),
                        load(*cameras_container_config(s, "active", o), "cameras.yaml", 0),
                        load(*viz_container_config(s, "active", o), "viz.yaml", 0)}) {
    EXPECT_EQ(c.dds.discovery, "client");
    EXPECT_EQ(c.dds.discovery_servers, want);
  }
}

TEST(LaunchPlan, TheFilterIsToldTheSimulatedVioNoiseAsSimulateTellsIt) {
  sim::Scenario s = sim::load_scenario_file(testing::source_dir() + "/config/scenarios/line4.yaml");
  s.vio.position_noise = {0.02, 0.03, 0.01};
  const YAML::Node cfg = drone_container_config(s, "passive", LaunchOptions{});
  for (const auto& c : cfg["components"])
    if (c["component"].as<std::string>() == "drift_estimator") {
      EXPECT_EQ(c["params"]["vio_position_noise"].as<std::vector<double>>(), (std::vector<double>{0.02, 0.03, 0.01}));
      EXPECT_EQ(c["params"]["vio_attitude_noise"].as<double>(), 0.0);
      return;
    }
  ADD_FAILURE() << "no drift_estimator";
}

// Every container of a rendered --viz run (drone, sim, cameras, viz), parsed
// as the containers parse their configs.
std::vector<runtime::ContainerConfig> every_container(const sim::Scenario& s, const LaunchOptions& o) {
  const auto load = [](const YAML::Node& n, const char* file, int id) {
    return runtime::ContainerConfig::from_yaml(YAML::Load(to_yaml_text(n, "x")), file, id);
  };
  return {load(drone_container_config(s, "active", o), "drone.yaml", 2),
          load(sim_container_config(s, "active", o, "r.json"), "sim.yaml", 0),
          load(*cameras_container_config(s, "active", o), "cameras.yaml", 0),
          load(*viz_container_config(s, "active", o), "viz.yaml", 0)};
}

// --dds-lease (issue 18): every container of the run announces that lease;
// without the option the DdsConfig default stays.
TEST(LaunchPlan, DdsLeaseReachesEveryContainer) {
  LaunchOptions o = line4_options();
  o.perception = "rendered";
  o.viz = true;
  const sim::Scenario s = load_effective_scenario(o);
  EXPECT_EQ(every_container(s, o)[0].dds.lease_duration_s, runtime::DdsConfig{}.lease_duration_s);
  o.dds_lease_s = 8.0;
  for (const auto& c : every_container(s, o)) {
    EXPECT_EQ(c.dds.lease_duration_s, 8.0);
    EXPECT_EQ(c.dds.announcement_period_s, runtime::DdsConfig{}.announcement_period_s);
  }
  // --dds-announce too; a period over half the lease is the containers' config error.
  o.dds_announce_s = 3.0;
  for (const auto& c : every_container(s, o)) EXPECT_EQ(c.dds.announcement_period_s, 3.0);
  o.dds_announce_s = 5.0;
  EXPECT_THROW(every_container(s, o), std::exception);
}

// --drone-nice (issue 18, swarm100 on one host): only the drone containers
// get `--nice`; without the option none does.
TEST(LaunchPlan, DroneNiceGoesToTheDroneContainersOnly) {
  LaunchOptions o = line4_options();
  const std::vector<std::string> plain = drone_container_args(3, "d.yaml", 6, o);
  EXPECT_EQ(plain,
            (std::vector<std::string>{"container", "--drone-id", "3", "--config", "d.yaml", "--swarm-size", "6"}));
  o.drone_nice = 10;
  const std::vector<std::string> nicer = drone_container_args(3, "d.yaml", 6, o);
  ASSERT_EQ(nicer.size(), plain.size() + 2);
  EXPECT_EQ(nicer[plain.size()], "--nice");
  EXPECT_EQ(nicer[plain.size() + 1], "10");
  // The sim, cameras and viz containers are spawned with container_args at
  // the launcher's own niceness (launch_cli), and their configs carry none.
  EXPECT_EQ(container_args(0, "s.yaml", 6),
            (std::vector<std::string>{"container", "--drone-id", "0", "--config", "s.yaml", "--swarm-size", "6"}));
  const sim::Scenario s = load_effective_scenario(o);
  EXPECT_EQ(to_yaml_text(sim_container_config(s, "active", o, "r.json"), "x").find("nice"), std::string::npos);
}

// --no-parameter-services (issue 18, swarm100): every container of the run
// without them; by default every one serves them.
TEST(LaunchPlan, NoParameterServicesReachesEveryContainer) {
  LaunchOptions o = line4_options();
  o.perception = "rendered";
  o.viz = true;
  const sim::Scenario s = load_effective_scenario(o);
  for (const auto& c : every_container(s, o)) EXPECT_TRUE(c.settings.parameter_services);
  o.parameter_services = false;
  for (const auto& c : every_container(s, o)) EXPECT_FALSE(c.settings.parameter_services);
}

// The launcher's stop grace grows with the run (issue 18): 48 containers on
// 2 cores did not stop within a fixed 3 s and the run was reported failed.
TEST(LaunchPlan, StopGraceGrowsWithTheNumberOfContainers) {
  using std::chrono::duration;
  EXPECT_DOUBLE_EQ(duration<double>(runtime::stop_grace(0)).count(), 3.0);
  EXPECT_DOUBLE_EQ(duration<double>(runtime::stop_grace(5)).count(), 4.25);
  EXPECT_DOUBLE_EQ(duration<double>(runtime::stop_grace(101)).count(), 28.25);
  EXPECT_DOUBLE_EQ(duration<double>(runtime::stop_grace(-3)).count(), 3.0);
}

// The launcher's patience includes the simulator's start budget: at N = 100
// (issue 18) the world_sim was given 1500 s to become operational and the
// launcher gave up after 660 s.
TEST(LaunchPlan, WallBudgetIncludesTheSimulatorsStartBudget) {
  LaunchOptions o = line4_options();
  o.speed = 0.1;
  sim::Scenario s = load_effective_scenario(o);
  s.flight.distance = 10.0;
  s.header.duration_s = 0.0;
  const double flight_s = 10.0 / s.flight.speed + 10.0;
  EXPECT_NEAR(launch_wall_budget_s(s, "active", o), 3.0 * flight_s / 0.1 + 60.0 + 10.0, 1e-9);
  s.components["world_sim"]["start_timeout_s"] = 1500.0;
  EXPECT_NEAR(launch_wall_budget_s(s, "active", o), 3.0 * flight_s / 0.1 + 1500.0 + 10.0, 1e-9);
}

TEST(LaunchPlan, DiscoveryServerListIsCheckedEntryByEntry) {
  EXPECT_EQ(parse_discovery_servers("10.0.0.1:11811"), std::vector<std::string>{"10.0.0.1:11811"});
  for (const char* bad : {"", "127.0.0.1", "127.0.0.1:0", "127.0.0.1:65536", "127.0.0:11811", "127.0.0.256:1",
                          "localhost:11811", "127.0.0.1:11811,,127.0.0.1:11812", "127.0.0.1:x", "127.0.0.1:11811,",
                          ",127.0.0.1:11811", "127.0.0.1.:11811", "127.0.0.1:11811x"}) {
    try {
      parse_discovery_servers(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--discovery-servers"), std::string::npos) << e.what();
    }
  }
}

TEST(LaunchPlan, ParametersComeFromTheScenarioAndItsComponentsSection) {
  const std::string dir = testing::temp_dir("launch_plan");
  const std::string path = dir + "/s.yaml";
  {
    std::ifstream in(testing::source_dir() + "/config/scenarios/line4.yaml");
    std::ofstream out(path);
    out << in.rdbuf() << "\ncomponents:\n  yaw_planner: {threshold: 0.15}\n  drift_estimator: {drift_rate_hz: 5}\n";
  }
  LaunchOptions o = line4_options();
  o.scenario_path = path;
  o.seed = 42;
  o.duration_s = 12.0;
  const sim::Scenario s = load_effective_scenario(o);
  EXPECT_EQ(s.header.seed, 42);
  EXPECT_DOUBLE_EQ(s.header.duration_s, 12.0);
  const YAML::Node cfg = drone_container_config(s, "active", o);
  YAML::Node planner, executor, estimator;
  for (const auto& c : cfg["components"]) {
    if (c["component"].as<std::string>() == "yaw_planner") planner = c["params"];
    if (c["component"].as<std::string>() == "observation_executor") executor = c["params"];
    if (c["component"].as<std::string>() == "drift_estimator") estimator = c["params"];
  }
  EXPECT_DOUBLE_EQ(planner["sensing_range"].as<double>(), s.detection.range);
  EXPECT_DOUBLE_EQ(planner["threshold"].as<double>(), 0.15);
  EXPECT_DOUBLE_EQ(executor["max_range"].as<double>(), s.detection.range + 1.0);
  EXPECT_DOUBLE_EQ(executor["a_max"].as<double>(), s.flight.max_accel);
  EXPECT_DOUBLE_EQ(estimator["drift_rate_hz"].as<double>(), 5.0);
  const YAML::Node simc = sim_container_config(s, "active", o, "r.json");
  EXPECT_EQ(simc["components"][0]["params"]["seed"].as<int>(), 42);
  EXPECT_DOUBLE_EQ(simc["components"][0]["params"]["duration_s"].as<double>(), 12.0);
}

TEST(LaunchPlan, BadScenarioKeyIsNamed) {
  const std::string dir = testing::temp_dir("launch_plan_bad");
  std::ofstream(dir + "/bad.yaml") << "name: bad\ndrones: 2\nflight: {speeed: 1.0}\n";
  LaunchOptions o;
  o.scenario_path = dir + "/bad.yaml";
  try {
    load_effective_scenario(o);
    FAIL() << "no error";
  } catch (const params::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("speeed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
  }
}

TEST(LaunchPlan, CheckedInTemplatesAreTheGeneratorsOutput) {
  // config/containers/{sim,drone_sim}.yaml document what a run of line4 in
  // active mode loads; they must not drift from the generator.
  LaunchOptions o = line4_options();
  o.scenario_path = "config/scenarios/line4.yaml";
  o.domain = 0;
  sim::Scenario s = sim::load_scenario_file(testing::source_dir() + "/" + o.scenario_path);
  const auto canon = [](const YAML::Node& n) { return YAML::Dump(YAML::Load(YAML::Dump(n))); };
  EXPECT_EQ(canon(YAML::LoadFile(testing::source_dir() + "/config/containers/drone_sim.yaml")),
            canon(drone_container_config(s, "active", o)));
  EXPECT_EQ(canon(YAML::LoadFile(testing::source_dir() + "/config/containers/sim.yaml")),
            canon(sim_container_config(s, "active", o, "out/launch/active/result.json")));
}

TEST(LaunchPlan, SwarmSizeCountsEveryContainerOfTheRun) {
  LaunchOptions o = line4_options();
  const sim::Scenario s = load_effective_scenario(o);
  EXPECT_EQ(launch_participants(s, "active", o), 4 + 1);  // drones + sim
  o.perception = "rendered";
  EXPECT_EQ(launch_participants(s, "active", o), 4 + 2);  // + cameras
  EXPECT_EQ(launch_participants(s, "vio", o), 4 + 1);     // no cameras without detections
  o.viz = true;
  EXPECT_EQ(launch_participants(s, "passive", o), 4 + 3);
}

TEST(LaunchPlan, DefaultDomainFollowsTheEnvironment) {
  const char* old = std::getenv("SWARMSIGHT_DOMAIN_ID");
  const std::string saved = old ? old : "";
  const char* old_ros = std::getenv("ROS_DOMAIN_ID");
  const std::string saved_ros = old_ros ? old_ros : "";
  unsetenv("ROS_DOMAIN_ID");
  setenv("SWARMSIGHT_DOMAIN_ID", "57", 1);
  EXPECT_EQ(default_domain(1234), 57);
  EXPECT_EQ(default_domain_source(), "SWARMSIGHT_DOMAIN_ID");
  setenv("SWARMSIGHT_DOMAIN_ID", "junk", 1);
  EXPECT_EQ(default_domain(1234), 1 + 1234 % 232);
  EXPECT_EQ(default_domain_source(), "pid");
  unsetenv("SWARMSIGHT_DOMAIN_ID");
  for (long pid : {1L, 231L, 232L, 99999L}) {
    EXPECT_GE(default_domain(pid), 1);
    EXPECT_LE(default_domain(pid), 232);
  }
  // A ROS 2 user's domain is honoured; the tests' own variable wins over it.
  setenv("ROS_DOMAIN_ID", "0", 1);
  EXPECT_EQ(default_domain(1234), 0);
  EXPECT_EQ(default_domain_source(), "ROS_DOMAIN_ID");
  setenv("SWARMSIGHT_DOMAIN_ID", "57", 1);
  EXPECT_EQ(default_domain(1234), 57);
  unsetenv("SWARMSIGHT_DOMAIN_ID");
  setenv("ROS_DOMAIN_ID", "233", 1);  // outside ROS 2's range: ignored
  EXPECT_EQ(default_domain(1234), 1 + 1234 % 232);
  unsetenv("ROS_DOMAIN_ID");
  if (old) setenv("SWARMSIGHT_DOMAIN_ID", saved.c_str(), 1);
  if (old_ros) setenv("ROS_DOMAIN_ID", saved_ros.c_str(), 1);
}

TEST(LaunchPlan, WatchCommandIsTheRos2EchoOfTheCorrectedOdometry) {
  EXPECT_EQ(watch_command(17, "active"), "ROS_DOMAIN_ID=17 ros2 topic echo /drone_0/odometry");
  EXPECT_EQ(watch_command(0, "passive"), "ROS_DOMAIN_ID=0 ros2 topic echo /drone_0/odometry");
  EXPECT_EQ(watch_command(3, "vio"), "ROS_DOMAIN_ID=3 ros2 topic echo /drone_0/vio/odometry");
}

TEST(ModeReportIo, RoundTripsExactly) {
  sim::ModeReport r;
  r.mode = "active";
  r.summary.samples = 3;
  r.summary.rpe_paper_final = 0.1 + 0.2;
  r.summary.rpe_paper_mean = 1.0 / 3.0;
  r.summary.min_separation_m = std::numeric_limits<double>::infinity();
  r.summary.rmse_m = {0.25, 1e-17};
  r.summary.path_length_m = {30.0, 29.5};
  r.summary.collisions_drone_tree = 2;
  r.rpe = {{0.0, 0.0, 0.0, 0.0}, {0.1, 0.123456789012345678, 0.5, 0.01}};
  r.tracks = {{{0.0, {1, 2, 3}, {1.1, 2.2, 3.3}}}, {}};
  r.tasks = sim::TaskCounts{10, 8, 1, 1, 7, 1};
  r.detections_used = 1234;
  r.extra["x"] = 5;
  const sim::ModeReport b = sim::mode_report_from_json(nlohmann::json::parse(sim::mode_report_to_json(r).dump()));
  EXPECT_EQ(b.mode, "active");
  EXPECT_EQ(b.summary.rpe_paper_final, r.summary.rpe_paper_final);
  EXPECT_EQ(b.summary.rpe_paper_mean, r.summary.rpe_paper_mean);
  EXPECT_TRUE(std::isinf(b.summary.min_separation_m));
  EXPECT_EQ(b.summary.rmse_m, r.summary.rmse_m);
  EXPECT_EQ(b.summary.collisions(), 2);
  ASSERT_EQ(b.rpe.size(), 2u);
  EXPECT_EQ(b.rpe[1].rpe_paper, r.rpe[1].rpe_paper);
  ASSERT_EQ(b.tracks.size(), 2u);
  EXPECT_EQ(b.tracks[0][0].p_est, r.tracks[0][0].p_est);
  ASSERT_TRUE(b.tasks);
  EXPECT_EQ(b.tasks->completed, 7);
  EXPECT_EQ(b.detections_used.value_or(0), 1234);
  EXPECT_EQ(b.extra["x"], 5);
  EXPECT_THROW(sim::mode_report_from_json(nlohmann::json{{"mode", "vio"}}, "r.json"), std::runtime_error);
}

}  // namespace
}  // namespace swarmsight::launch
