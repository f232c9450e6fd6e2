// `swarmsight container`: runs one drone's container until SIGINT/SIGTERM or --duration.
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <yaml-cpp/yaml.h>

#include "swarmsight/apps/cli.hpp"
#include "swarmsight/runtime/container.hpp"
#include "swarmsight/runtime/participant.hpp"
#include "swarmsight/runtime/process_group.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::runtime {
namespace {

/// A container of just these components with their default parameters, on
/// loopback, no status, no ROS graph entry: for listing their ports.
YAML::Node listing_config(const std::vector<std::string>& names) {
  YAML::Node root;
  root["container"]["leader"] = "off";
  root["container"]["status_period_s"] = 0.0;
  root["container"]["ros_discovery_info"] = false;
  root["dds"]["transport"] = "udp";
  root["dds"]["interfaces"].push_back("127.0.0.1");
  root["dds"]["initial_peers"].push_back("127.0.0.1");
  for (const auto& n : names) {
    YAML::Node c;
    c["component"] = n;
    root["components"].push_back(c);
  }
  return root;
}

/// "<component> -> <topic> <type> [<preset>]" per port, then
/// "<component> => blackboard:<name> <type> [shared|used]" per shared object.
std::string ports_text(const Container& c) {
  std::string out;
  char buf[512];
  for (const auto& comp : c.components()) {
    for (const auto& p : comp->ports()) {
      std::snprintf(buf, sizeof(buf), "%s %s %s %s [%s]\n", comp->name().c_str(),
                    p.direction == PortInfo::Direction::kIn ? "<-" : "->", p.ros_topic.c_str(), p.ros_type.c_str(),
                    to_string(p.qos));
      out += buf;
    }
    for (const auto& o : comp->shared_objects()) {
      const bool shares = o.direction == PortInfo::Direction::kOut;
      std::snprintf(buf, sizeof(buf), "%s %s blackboard:%s %s [%s]\n", comp->name().c_str(), shares ? "=>" : "<=",
                    o.name.c_str(), o.type.c_str(), shares ? "shared" : "used");
      out += buf;
    }
  }
  return out;
}

/// "/drone_3/odometry" -> "/drone_<i>/odometry": one row for every drone's copy of a port.
std::string per_drone(const std::string& topic) { return std::regex_replace(topic, std::regex("^/drone_[0-9]+/"), "/drone_<i>/"); }

/// One table per component, per-drone topics as /drone_<i>/ (docs/ports.md is generated from this).
std::string ports_markdown(const Container& c) {
  std::string out;
  for (const auto& comp : c.components()) {
    out += "### `" + comp->type_name() + "`" + (comp->leader_only() ? " (leader only)" : "") + "\n\n";
    out += "| dir | topic / object | type | QoS |\n| --- | --- | --- | --- |\n";
    std::set<std::string> rows;
    for (const auto& p : comp->ports()) {
      const std::string row = std::string("| ") + (p.direction == PortInfo::Direction::kIn ? "in" : "out") + " | `" +
                              per_drone(p.ros_topic) + "` | " + p.ros_type + " | " + to_string(p.qos) +
                              (p.note.empty() ? "" : " (" + p.note + ")") + " |\n";
      if (rows.insert(row).second) out += row;
    }
    for (const auto& o : comp->shared_objects())
      out += std::string("| ") + (o.direction == PortInfo::Direction::kIn ? "uses" : "shares") + " | blackboard `" +
             o.name + "` | " + o.type + " | — |\n";
    out += "\n";
  }
  return out;
}

int run_container(int argc, char** argv) {
  CLI::App app{"Run one drone: a DDS participant with the components of a container config loaded into it.\n"
               "Stops cleanly on SIGINT/SIGTERM (or after --duration). Exit codes: 0 ok, 1 runtime error,\n"
               "2 bad config or a component that failed to load.",
               argv[0]};
  uint32_t drone_id = 0;
  std::string config;
  double duration = 0.0;
  int domain = -1;
  int swarm_size = -1;
  int nice_increment = 0;
  std::vector<std::string> list_names;
  std::string list_format = "text";
  app.add_option("--drone-id", drone_id, "this drone's id (also in the participant's USER_DATA); 0 with --list-ports NAME");
  app.add_option("--config", config, "container config YAML (see docs/architecture.md)");
  app.add_option("--duration", duration, "stop after this many seconds of wall time (0 = run until a signal)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--domain", domain, "DDS domain id (overrides the config and SWARMSIGHT_DOMAIN_ID)")
      ->check(CLI::Range(0, 232));
  app.add_option("--swarm-size", swarm_size,
                 "participants of the whole swarm, every role (overrides dds.swarm_size; launchers set it)")
      ->check(CLI::Range(0, 100000));
  app.add_option("--nice", nice_increment,
                 "raise this process's niceness by N before any thread starts (every thread inherits it); "
                 "`launch --drone-nice` uses it so that on one shared host the simulator, the world, is not "
                 "starved by 100 drones")
      ->check(CLI::Range(0, 19));
  auto* list_opt = app.add_option("--list-ports", list_names,
                                  "print the ports (topic, type, QoS preset, direction) and blackboard objects of every "
                                  "component after loading, then run; with component NAMEs and no --config: load only "
                                  "those, with default parameters, print and exit")
                       ->expected(0, -1);
  app.add_option("--list-format", list_format, "text (one line per port) | markdown (a table per component)")
      ->check(CLI::IsMember({"text", "markdown"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const bool list_ports = list_opt->count() > 0;
  const bool list_only = list_ports && !list_names.empty() && config.empty();
  if (config.empty() && !list_only) {
    std::fprintf(stderr, "swarmsight container: --config is required (or --list-ports NAME...)\n");
    return 2;
  }
  if (!list_only && app.count("--drone-id") == 0) {
    std::fprintf(stderr, "swarmsight container: --drone-id is required\n");
    return 2;
  }

  // Before any thread exists: threads take the niceness of the thread that creates them.
  if (nice_increment > 0) {
    errno = 0;
    if (nice(nice_increment) == -1 && errno != 0) {
      std::fprintf(stderr, "swarmsight container: --nice %d: %s\n", nice_increment, std::strerror(errno));
      return 2;
    }
  }

  // Block the stop signals before any thread exists, so every thread inherits
  // the mask and only sigtimedwait below ever sees them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  if (!stop_with_parent()) {
    std::fprintf(stderr, "swarmsight container: drone %u: the launcher that started it is gone\n", drone_id);
    return 1;
  }

  ContainerConfig cfg;
  try {
    cfg = list_only ? ContainerConfig::from_yaml(listing_config(list_names), "--list-ports", drone_id)
                    : ContainerConfig::from_file(config, drone_id);
    if (domain >= 0) cfg.dds.domain_id = domain, setenv("SWARMSIGHT_DOMAIN_ID", std::to_string(domain).c_str(), 1);
    if (swarm_size >= 0) cfg.dds.swarm_size = swarm_size;
    initial_peers_range(cfg.dds, effective_domain_id(cfg.dds));  // a swarm that cannot fit is a config error (exit 2)
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarmsight container: %s\n", e.what());
    return 2;
  }

  int rc = 0;
  try {
    Container c(cfg);
    try {
      c.load();
    } catch (const LoadError& e) {
      std::fprintf(stderr, "swarmsight container: drone %u: %s\n", drone_id, e.what());
      return 2;
    }
    if (list_ports) {
      std::fputs(list_format == "markdown" ? ports_markdown(c).c_str() : ports_text(c).c_str(), stdout);
      std::fflush(stdout);
      if (list_only) {
        c.shutdown();
        return 0;
      }
    }
    c.start();
    std::fprintf(stderr, "swarmsight container: drone %u running %zu component(s)%s\n", drone_id,
                 c.components().size(), c.failures().empty() ? "" : " (some failed to load, see above)");

    const auto start = std::chrono::steady_clock::now();
    int sig = 0;
    while (true) {
      timespec ts{0, 100 * 1000 * 1000};
      if (duration > 0.0) {
        const double left = duration - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (left <= 0.0) break;
        if (left < 0.1) ts = {0, static_cast<long>(left * 1e9)};
      } else {
        ts = {1, 0};
      }
      sig = sigtimedwait(&stop_signals, nullptr, &ts);
      if (sig > 0) break;
    }
    const auto t0 = std::chrono::steady_clock::now();
    c.shutdown();
    std::fprintf(stderr, "swarmsight container: drone %u stopped%s in %.0f ms\n", drone_id,
                 sig > 0 ? (sig == SIGINT ? " on SIGINT" : " on SIGTERM") : "",
                 std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarmsight container: drone %u: %s\n", drone_id, e.what());
    rc = 1;
  }
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
  // The container is shut down: its participant is deleted and every thread
  // of ours joined. Skip the static destructors: what is left there is Fast
  // DDS 2.9's singletons (log thread, shared-memory watchdog, participant
  // factory), which tear down threads at exit without a common order. A
  // thread object destroyed while joinable there is exactly "terminate called
  // without an active exception", seen once at SIGTERM in a 48-container run
  // (issue 18; not reproduced, see docs/networking.md). Logs are flushed
  // first. The sanitizer builds keep the normal exit (LeakSanitizer's check
  // runs there).
  eprosima::fastdds::dds::Log::Flush();
  std::fflush(nullptr);
  std::_Exit(rc);
#endif
  return rc;
}

}  // namespace
}  // namespace swarmsight::runtime

SWARMSIGHT_REGISTER_COMMAND(container, "Run one drone's component container", swarmsight::runtime::run_container);
