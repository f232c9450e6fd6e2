// `swarmsight launch`: a scenario flown by real processes over Fast DDS on
// loopback. Per mode (vio, passive, active; fresh processes each): one sim
// container (world_sim) and one `swarmsight container` per drone, configs
// generated into DIR/<mode>/ (launch_plan.hpp), progress relayed from the
// simulator's log, everything stopped when the simulator has written the
// mode's result (or on Ctrl-C, or when a process dies), stale Fast DDS shared
// memory removed, and the report written to DIR with sim::write_report.
//
// Exit codes: 0 ok; 1 a process died or failed (listed in report.json
// "failures") or a run timed out; 2 bad command line or scenario (nothing
// started); 130 interrupted (SIGINT/SIGTERM).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "swarmsight/apps/cli.hpp"
#include "swarmsight/common/params.hpp"
#include "swarmsight/launch/launch_plan.hpp"
#include "swarmsight/runtime/participant.hpp"
#include "swarmsight/runtime/process_group.hpp"
#include "swarmsight/sim/mode_report_io.hpp"
#include "swarmsight/sim/report.hpp"
#include "swarmsight/sim/sim_world.hpp"

namespace swarmsight::launch {
namespace {

namespace fs = std::filesystem;
using runtime::ProcessGroup;

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  return n > 0 ? std::string(buf, static_cast<size_t>(n)) : "swarmsight";
}

/// Reads the lines appended to a log since the last call.
class LogTail {
 public:
  explicit LogTail(std::string path) : path_(std::move(path)) {}
  std::vector<std::string> new_lines() {
    std::vector<std::string> out;
    std::ifstream f(path_);
    if (!f) return out;
    f.seekg(static_cast<std::streamoff>(offset_));
    std::string chunk((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::size_t start = 0;
    for (std::size_t nl; (nl = chunk.find('\n', start)) != std::string::npos; start = nl + 1)
      out.push_back(chunk.substr(start, nl - start));
    offset_ += start;  // a partial last line is read again next time
    return out;
  }

 private:
  std::string path_;
  std::size_t offset_ = 0;
};

struct ModeRun {
  bool ok = false;
  bool interrupted = false;
  double wall_s = 0.0;
  std::optional<sim::ModeReport> report;
};

class Launcher {
 public:
  Launcher(LaunchOptions o, sim::Scenario s, std::string out, sigset_t signals)
      : o_(std::move(o)), s_(std::move(s)), out_(std::move(out)), signals_(signals) {}

  ModeRun run_mode(const std::string& mode) {
    ModeRun run;
    const fs::path dir = fs::path(out_) / mode;
    fs::create_directories(dir);
    const std::string result = (dir / "result.json").string();
    std::error_code ec;
    fs::remove(result, ec);
    const std::string sim_cfg = (dir / "sim.yaml").string(), drone_cfg = (dir / "drone.yaml").string();
    std::ofstream(sim_cfg) << to_yaml_text(sim_container_config(s_, mode, o_, result),
                                           "sim container of a `swarmsight launch` run (generated)");
    std::ofstream(drone_cfg) << to_yaml_text(drone_container_config(s_, mode, o_),
                                             "drone container of a `swarmsight launch` run (generated)");

    const std::optional<YAML::Node> cameras = cameras_container_config(s_, mode, o_);
    const std::string cameras_cfg = (dir / "cameras.yaml").string();
    if (cameras)
      std::ofstream(cameras_cfg) << to_yaml_text(*cameras, "camera container of a `swarmsight launch` run (generated)");
    const std::optional<YAML::Node> viz = viz_container_config(s_, mode, o_);
    const std::string viz_cfg = (dir / "viz.yaml").string();
    if (viz) std::ofstream(viz_cfg) << to_yaml_text(*viz, "viz container of a `swarmsight launch` run (generated)");

    ProcessGroup group;
    const std::string exe = self_exe();
    const std::vector<std::string> env{"SWARMSIGHT_DOMAIN_ID=" + std::to_string(o_.domain)};
    // Every container probes (and checks discovery of) the whole run.
    const int participants = launch_participants(s_, mode, o_);
    const auto grace = runtime::stop_grace(participants);
    const auto t0 = std::chrono::steady_clock::now();
    // The simulator, cameras and viz keep the launcher's priority (--drone-nice is the drones').
    const auto spawn = [&](const std::string& name, std::vector<std::string> args) {
      args.insert(args.begin(), exe);
      group.spawn(name, args, env, (dir / (name + ".log")).string());
    };
    try {
      spawn("sim", container_args(0, sim_cfg, participants));
      if (cameras) spawn("cameras", container_args(0, cameras_cfg, participants));
      if (viz) spawn("viz", container_args(0, viz_cfg, participants));
      for (int i = 0; i < s_.drones(); ++i)
        spawn("drone_" + std::to_string(i), drone_container_args(i, drone_cfg, participants, o_));
    } catch (const std::exception& e) {
      failures_.push_back({{"mode", mode}, {"process", "launcher"}, {"end", e.what()}});
      group.stop_all(grace);
      return run;
    }
    {
      std::ofstream pids(fs::path(out_) / "pids.txt", std::ios::app);
      for (const auto& c : group.children()) pids << mode << " " << c.name << " " << c.pid << "\n";
    }
    std::fprintf(stderr,
                 "[launch] %s: sim%s%s + %d drone containers started (domain %d, %.0f%% DDS loss, %s discovery, logs "
                 "in %s)\n",
                 mode.c_str(), cameras ? " + cameras" : "", viz ? " + viz" : "", s_.drones(), o_.domain,
                 o_.dds_loss_percent, o_.discovery_servers.empty() ? "simple" : "discovery-server client", dir.c_str());
    std::fprintf(stderr, "[launch] %s: watch it with: %s\n", mode.c_str(), watch_command(o_.domain, mode).c_str());
    if (viz)
      std::fprintf(stderr, "[launch] %s: markers on /swarm/markers (frame swarm/odom), ROS_DOMAIN_ID=%d\n", mode.c_str(),
                   o_.domain);
    if (o_.foxglove_port > 0)
      std::fprintf(stderr, "[launch] %s: Foxglove: Open connection -> Foxglove WebSocket -> ws://127.0.0.1:%d\n",
                   mode.c_str(), o_.foxglove_port);
    else if (o_.foxglove_port == 0)
      std::fprintf(stderr, "[launch] %s: Foxglove: the bridge's port is in %s\n", mode.c_str(),
                   (dir / "viz.log").c_str());

    // Wall budget: the flight at the requested speed three times over, plus the start budget.
    const double budget = launch_wall_budget_s(s_, mode, o_);
    LogTail tail((dir / "sim.log").string());
    bool done = false, failed = false;
    while (true) {
      timespec ts{0, 100 * 1000 * 1000};
      if (sigtimedwait(&signals_, nullptr, &ts) > 0) {
        run.interrupted = true;
        break;
      }
      for (const std::string& line : tail.new_lines()) {
        const auto p = line.find("progress: ");
        if (p != std::string::npos) std::fprintf(stderr, "[launch] %s\n", line.substr(p + 10).c_str());
        else if (line.find("[error]") != std::string::npos) std::fprintf(stderr, "[launch] sim: %s\n", line.c_str());
      }
      if (fs::exists(result)) {
        done = true;
        break;
      }
      bool died = false;
      for (size_t i : group.poll()) {
        const auto& c = group.children()[i];
        std::fprintf(stderr, "[launch] %s: %s ended early: %s (log %s)\n", mode.c_str(), c.name.c_str(),
                     runtime::describe_end(c).c_str(), c.log_path.c_str());
        failures_.push_back({{"mode", mode}, {"process", c.name}, {"end", runtime::describe_end(c)}, {"log", c.log_path}});
        died = true;
      }
      if (died) {
        failed = true;
        break;
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (wall > budget) {
        std::fprintf(stderr, "[launch] %s: no result after %.0f s of wall time: giving up\n", mode.c_str(), wall);
        failures_.push_back({{"mode", mode}, {"process", "sim"}, {"end", "timeout: no result after " +
                                                                              std::to_string(static_cast<int>(wall)) + " s"}});
        failed = true;
        break;
      }
    }
    run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    group.stop_all(grace);
    // A process that had to be killed, or that failed on the way out, is a failure too.
    for (const auto& c : group.children()) {
      const bool recorded = std::any_of(failures_.begin(), failures_.end(), [&](const nlohmann::json& f) {
        return f["mode"] == mode && f["process"] == c.name;
      });
      if (recorded || run.interrupted) continue;
      if (c.term_signal != 0 || c.exit_code != 0) {
        failures_.push_back({{"mode", mode}, {"process", c.name}, {"end", runtime::describe_end(c) + " (at stop)"},
                             {"log", c.log_path}});
        failed = true;
      }
    }
    const int cleaned = runtime::clean_stale_shm();
    if (cleaned) std::fprintf(stderr, "[launch] removed %d stale shared-memory files\n", cleaned);
    if (done) {
      try {
        std::ifstream f(result);
        const nlohmann::json j = nlohmann::json::parse(f);
        if (j.contains("error")) {
          // The simulator gave up (e.g. the drones never came up).
          failures_.push_back({{"mode", mode}, {"process", "sim"}, {"end", "error: " + j["error"].get<std::string>()},
                               {"log", (dir / "sim.log").string()}});
          std::fprintf(stderr, "[launch] %s: the simulator gave up: %s\n", mode.c_str(),
                       j["error"].get<std::string>().c_str());
        } else {
          run.report = sim::mode_report_from_json(j, result);
          run.ok = !failed;
        }
      } catch (const std::exception& e) {
        failures_.push_back({{"mode", mode}, {"process", "sim"}, {"end", std::string("bad result: ") + e.what()}});
      }
    }
    return run;
  }

  const std::vector<nlohmann::json>& failures() const { return failures_; }

 private:
  LaunchOptions o_;
  sim::Scenario s_;
  std::string out_;
  sigset_t signals_;
  std::vector<nlohmann::json> failures_;
};

int launch_main(int argc, char** argv) {
  CLI::App app{"Fly a scenario with real processes: the simulator container and one container per drone over\n"
               "Fast DDS on loopback; writes the report (report.json, rpe.csv, plots, summary.md) into --out.\n"
               "Exit codes: 0 ok, 1 a process died or timed out, 2 bad arguments or scenario, 130 interrupted.",
               argv[0]};
  LaunchOptions o;
  std::string mode = "all", out_dir = "out/launch";
  int domain = -1;
  app.add_option("file", o.scenario_path, "scenario YAML file")->required();
  app.add_option("--mode", mode, "active|passive|vio|omni|all (all = vio, passive, active)")
      ->check(CLI::IsMember({"active", "passive", "vio", "omni", "all"}));
  app.add_option("--fidelity", o.fidelity, "override the scenario's fidelity: realistic | ideal")
      ->check(CLI::IsMember({"realistic", "ideal"}));
  app.add_option("--seed", o.seed, "override the scenario seed")->check(CLI::Range(0LL, 9000000000000000LL));
  app.add_option("--speed", o.speed, "sim time per wall time (default 4; as far as the CPUs allow)")
      ->check(CLI::Range(0.01, 1000.0));
  app.add_option("--duration", o.duration_s, "override duration_s [s of sim time]")->check(CLI::PositiveNumber);
  app.add_option("--distance", o.distance, "override flight.distance [m]")->check(CLI::PositiveNumber);
  app.add_option("--out", out_dir, "report directory");
  app.add_option("--domain", domain, "DDS domain (default: $SWARMSIGHT_DOMAIN_ID, else $ROS_DOMAIN_ID, else from the pid)")
      ->check(CLI::Range(0, 232));
  app.add_option("--vio", o.vio, "nav_msgs (default) | px4 (a simulated PX4 per drone, px4_bridge in each container)")
      ->check(CLI::IsMember({"nav_msgs", "px4"}));
  app.add_option("--perception", o.perception, "geometric (default) | rendered (camera_sim + drone_detector)")
      ->check(CLI::IsMember({"geometric", "rendered"}));
  app.add_option("--detector", o.detector,
                 "drone_detector backend with --perception rendered: classical (default) | yolo (the learned model "
                 "shipped in models/)")
      ->check(CLI::IsMember({"classical", "yolo"}));
  app.add_option("--progress", o.progress_period_s, "sim seconds between progress lines")->check(CLI::NonNegativeNumber);
  app.add_option("--dds-loss", o.dds_loss_percent,
                 "TESTING: every container drops PERCENT of its outgoing DDS datagrams (discovery too)")
      ->check(CLI::Range(0.0, 99.0));
  app.add_option("--dds-loss-seed", o.dds_loss_seed, "seed of the --dds-loss drops")->check(CLI::Range(0, 1 << 29));
  std::string discovery_servers;
  app.add_option("--discovery-servers", discovery_servers,
                 "ip:port[,ip:port]: every container is a client of these Fast DDS discovery servers (primary "
                 "first: fast-discovery-server -i 0, -i 1 ...; start them yourself); default: simple discovery");
  app.add_option("--dds-lease", o.dds_lease_s,
                 "participant lease of every container [s] (default 2; a discovery server removes a client it has "
                 "not heard for this long)")
      ->check(CLI::Range(1.0, 600.0));
  app.add_option("--dds-announce", o.dds_announce_s,
                 "participant announcement period of every container [s] (default 0.5; at most half the lease): "
                 "simple discovery sends one to every probed port per period")
      ->check(CLI::Range(0.05, 300.0));
  app.add_option("--drone-nice", o.drone_nice,
                 "run the drone containers N nicer than the simulator (0..19): on one shared host 100 drones at "
                 "the simulator's priority starve it (the world) and its start-up takes many minutes")
      ->check(CLI::Range(0, 19));
  app.add_flag("!--no-parameter-services", o.parameter_services,
               "no ROS 2 parameter services or /parameter_events in any container of the run (`ros2 param` will not "
               "see them): ~108 fewer endpoints per drone container for discovery to carry, for large swarms");
  app.add_flag("--viz", o.viz,
               "also run viz_bridge (MarkerArray on /swarm/markers: point rviz2 or Foxglove at the run's domain)");
  std::string foxglove_port;
  auto* foxglove = app.add_option("--foxglove", foxglove_port,
                                  "also run foxglove_bridge (implies --viz): Foxglove WebSocket on ws://127.0.0.1:PORT "
                                  "(default 8765; 0 = a free port, printed in viz.log)")
                       ->expected(0, 1);
  std::string write_configs;
  app.add_option("--write-configs", write_configs,
                 "only write the container configs of each mode into DIR/<mode>/ and exit (nothing is started)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (foxglove->count() > 0) {
    try {
      size_t used = 0;
      o.foxglove_port = foxglove_port.empty() ? 8765 : std::stoi(foxglove_port, &used);
      if ((!foxglove_port.empty() && used != foxglove_port.size()) || o.foxglove_port < 0 || o.foxglove_port > 65535)
        throw std::out_of_range("port");
    } catch (const std::exception&) {
      std::fprintf(stderr, "error: --foxglove %s: not a TCP port (0..65535)\n", foxglove_port.c_str());
      return 2;
    }
  }
  if (!discovery_servers.empty()) {
    try {
      o.discovery_servers = parse_discovery_servers(discovery_servers);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    }
  }
  if (mode == "omni" && o.perception == "rendered") {
    std::fprintf(stderr,
                 "error: --mode omni needs --perception geometric (an omnidirectional camera is not rendered)\n");
    return 2;
  }
  o.domain = domain >= 0 ? domain : default_domain(static_cast<long>(getpid()));
  const std::string domain_source = domain >= 0 ? "--domain" : default_domain_source();

  // Everything that can be wrong with the input is found before any process starts.
  sim::Scenario s;
  try {
    s = load_effective_scenario(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  std::vector<std::string> modes;
  if (mode == "all") modes = {"vio", "passive", "active"};
  else modes = {mode};
  // Simple discovery on one host: the whole run must fit the domain's ports.
  try {
    for (const std::string& m : modes) {
      runtime::DdsConfig dds;
      dds.swarm_size = launch_participants(s, m, o);
      runtime::initial_peers_range(dds, o.domain);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s: %d drones do not fit one host (--domain %d)\n", e.what(), s.drones(), o.domain);
    return 2;
  }
  if (!write_configs.empty()) {
    for (const std::string& m : modes) {
      const fs::path d = fs::path(write_configs) / m;
      fs::create_directories(d);
      std::ofstream(d / "sim.yaml") << to_yaml_text(
          sim_container_config(s, m, o, (fs::path(out_dir) / m / "result.json").string()),
          "sim container of `swarmsight launch` (" + s.name() + ", mode " + m + ")");
      if (const auto c = cameras_container_config(s, m, o))
        std::ofstream(d / "cameras.yaml") << to_yaml_text(*c, "camera container of `swarmsight launch` (" + s.name() +
                                                                 ", mode " + m + ")");
      if (const auto c = viz_container_config(s, m, o))
        std::ofstream(d / "viz.yaml") << to_yaml_text(*c, "viz container of `swarmsight launch` (" + s.name() +
                                                             ", mode " + m + ")");
      std::ofstream(d / "drone.yaml") << to_yaml_text(drone_container_config(s, m, o),
                                                      "drone container of `swarmsight launch` (" + s.name() +
                                                          ", mode " + m + ")");
      std::printf("%s/{sim,drone}.yaml\n", d.c_str());
    }
    return 0;
  }
  try {
    fs::create_directories(out_dir);
    std::ofstream(fs::path(out_dir) / "pids.txt", std::ios::trunc) << "# mode process pid\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: cannot write to %s: %s\n", out_dir.c_str(), e.what());
    return 2;
  }

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::fprintf(stderr, "[launch] DDS domain %d (from %s); watch the run with: %s\n", o.domain, domain_source.c_str(),
               watch_command(o.domain, modes.front()).c_str());
  Launcher launcher(o, s, out_dir, signals);
  sim::ReportInput in;
  in.scenario = s.name();
  in.drones = s.drones();
  in.seed = s.header.seed;
  nlohmann::json walls = nlohmann::json::object();
  bool interrupted = false, failed = false;
  const auto t0 = std::chrono::steady_clock::now();
  for (const std::string& m : modes) {
    ModeRun r = launcher.run_mode(m);
    walls[m] = r.wall_s;
    if (r.report) {
      const auto& ws = r.report->extra.value("world_sim", nlohmann::json::object());
      in.duration_s = std::max(in.duration_s, ws.value("sim_time_s", 0.0));
      in.distance_m = std::max(in.distance_m, ws.value("distance_m", 0.0));
      in.modes.push_back(std::move(*r.report));
    }
    if (r.interrupted) {
      interrupted = true;
      break;
    }
    if (!r.ok) {
      failed = true;
      break;
    }
  }
  const double total_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  in.extra["failures"] = launcher.failures();
  in.extra["launch"] = {
      {"speed", o.speed},
      {"domain", o.domain},
      {"perception", o.perception},
      {"vio", o.vio},
      {"detector", o.detector},
      {"wall_time_s", walls},
      {"total_wall_time_s", total_wall},
      {"interrupted", interrupted},
      {"processes", "one sim container + one container per drone"},
      {"dds_loss_percent", o.dds_loss_percent},
      {"dds_loss_seed", o.dds_loss_seed},
      {"discovery", o.discovery_servers.empty() ? "simple" : "client"},
      {"discovery_servers", o.discovery_servers},
      {"dds_lease_s", o.dds_lease_s > 0.0 ? o.dds_lease_s : runtime::DdsConfig{}.lease_duration_s},
      {"dds_announce_s", o.dds_announce_s > 0.0 ? o.dds_announce_s : runtime::DdsConfig{}.announcement_period_s},
      {"drone_nice", o.drone_nice},
      {"parameter_services", o.parameter_services}};
  const sim::SimWorld world(s);  // the forest for the trajectory plot
  in.forest = &world.forest();
  try {
    const sim::ReportFiles files = sim::write_report(out_dir, in);
    for (const auto& w : files.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::printf("\n%-8s %14s %14s %12s %10s %8s\n", "mode", "final RPE [m]", "mean RPE [m]", "detections", "tasks", "wall [s]");
  for (const auto& m : in.modes)
    std::printf("%-8s %14.3f %14.3f %12lld %10lld %8.1f\n", m.mode.c_str(), m.summary.rpe_paper_final,
                m.summary.rpe_paper_mean, static_cast<long long>(m.detections_used.value_or(0)),
                static_cast<long long>(m.tasks ? m.tasks->sent : 0), walls.value(m.mode, 0.0));
  for (const auto& f : launcher.failures()) std::printf("FAILED: %s\n", f.dump().c_str());
  std::printf("report in %s (%.1f s wall)\n", out_dir.c_str(), total_wall);
  std::fflush(stdout);
  if (interrupted) return 130;
  if (failed || !launcher.failures().empty()) return 1;
  return 0;
}

}  // namespace
}  // namespace swarmsight::launch

SWARMSIGHT_REGISTER_COMMAND(launch, "Fly a scenario with real processes over DDS (sim + one container per drone)",
                            swarmsight::launch::launch_main);
