// `swarmsight container`: runs one drone's container until SIGINT/SIGTERM or --duration.
#include <signal.h>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "swarmsight/common/cli.hpp"
#include "swarmsight/runtime/process_group.hpp"
#include "swarmsight/runtime/container.hpp"
#include "swarmsight/runtime/registry.hpp"

namespace swarmsight::runtime {
namespace {

int run_container(int argc, char** argv) {
  CLI::App app{"Run one drone: a DDS participant with the components of a container config loaded into it.\n"
               "Stops cleanly on SIGINT/SIGTERM (or after --duration). Exit codes: 0 ok, 1 runtime error,\n"
               "2 bad config or a component that failed to load.",
               argv[0]};
  uint32_t drone_id = 0;
  std::string config;
  double duration = 0.0;
  int domain = -1;
  bool list_ports = false;
  int swarm_size = -1;
  app.add_option("--drone-id", drone_id, "this drone's id (also in the participant's USER_DATA)")->required();
  app.add_option("--config", config, "container config YAML (see docs/architecture.md)")->required();
  app.add_option("--duration", duration, "stop after this many seconds of wall time (0 = run until a signal)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--domain", domain, "DDS domain id (overrides the config and SWARMSIGHT_DOMAIN_ID)")
      ->check(CLI::Range(0, 232));
  app.add_option("--swarm-size", swarm_size,
                 "participants of the whole swarm, every role (overrides dds.swarm_size; launchers set it)")
      ->check(CLI::Range(0, 100000));
  app.add_flag("--list-ports", list_ports, "print every component's ports after loading, then run");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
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
    cfg = ContainerConfig::from_file(config, drone_id);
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
      for (const auto& comp : c.components())
        for (const auto& p : comp->ports())
          std::printf("%s %s %s %s [%s]\n", comp->name().c_str(), p.direction == PortInfo::Direction::kIn ? "<-" : "->",
                      p.ros_topic.c_str(), p.ros_type.c_str(), to_string(p.qos));
      std::fflush(stdout);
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
  return rc;
}

}  // namespace
}  // namespace swarmsight::runtime

SWARMSIGHT_REGISTER_COMMAND(container, "Run one drone's component container", swarmsight::runtime::run_container);
