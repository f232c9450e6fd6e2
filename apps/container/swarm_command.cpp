// `swarmsight swarm`: starts one container process per drone with the same
// config, shows progress, stops them all cleanly, and prints what each drone
// saw. The foundation's demo and a bench bring-up tool; `swarmsight launch`
// runs full simulated scenarios.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "swarmsight/apps/cli.hpp"
#include "swarmsight/runtime/participant.hpp"
#include "swarmsight/runtime/process_group.hpp"

namespace swarmsight::runtime {
namespace {

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  return n > 0 ? std::string(buf, static_cast<size_t>(n)) : "swarmsight";
}

int run_swarm(int argc, char** argv) {
  CLI::App app{"Start one container process per drone (same config), run for --duration seconds,\n"
               "stop them cleanly and print what each drone saw. Ctrl-C stops early.",
               argv[0]};
  std::string config;
  int drones = 4;
  int first_id = 0;
  double duration = 5.0;
  std::string log_dir;
  app.add_option("--config", config, "container config YAML")->required()->check(CLI::ExistingFile);
  // One host: Fast DDS's well-known ports of a domain hold 120 participant
  // ids (participant.hpp); kSpareParticipantIds stay free for tools.
  app.add_option("--drones", drones, "number of drones (one host: at most 112)")
      ->check(CLI::Range(1, kIdsPerDomainBlock - kSpareParticipantIds));
  app.add_option("--first-id", first_id, "id of the first drone")->check(CLI::Range(0, 100000));
  app.add_option("--duration", duration, "seconds to run")->check(CLI::PositiveNumber);
  app.add_option("--log-dir", log_dir, "where each container's log goes (default: a temporary folder)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (log_dir.empty()) log_dir = (std::filesystem::temp_directory_path() / ("swarmsight_swarm_" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(log_dir);

  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  ProcessGroup group;
  const std::string exe = self_exe();
  for (int i = 0; i < drones; ++i) {
    const int id = first_id + i;
    group.spawn("drone_" + std::to_string(id),
                {exe, "container", "--drone-id", std::to_string(id), "--config", config, "--swarm-size",
                 std::to_string(drones)},
                {},
                log_dir + "/drone_" + std::to_string(id) + ".log");
  }
  std::fprintf(stderr, "[swarm] %d containers started (logs in %s)\n", drones, log_dir.c_str());

  const auto start = std::chrono::steady_clock::now();
  bool interrupted = false, died = false;
  int last_report = -1;
  while (true) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (t >= duration) break;
    timespec ts{0, 100 * 1000 * 1000};
    if (sigtimedwait(&stop_signals, nullptr, &ts) > 0) {
      interrupted = true;
      break;
    }
    for (size_t i : group.poll()) {
      std::fprintf(stderr, "[swarm] %s ended early: %s\n", group.children()[i].name.c_str(),
                   describe_end(group.children()[i]).c_str());
      died = true;
    }
    if (static_cast<int>(t) != last_report) {
      last_report = static_cast<int>(t);
      std::fprintf(stderr, "[swarm] t=%2ds of %.0fs, %zu/%d containers running\n", last_report, duration,
                   group.running_count(), drones);
    }
  }
  std::fprintf(stderr, "[swarm] %s, stopping containers\n", interrupted ? "interrupted" : "time is up");
  group.stop_all(stop_grace(drones));
  const int cleaned = clean_stale_shm();
  if (cleaned) std::fprintf(stderr, "[swarm] removed %d stale shared-memory files\n", cleaned);

  int failures = 0, incomplete = 0, reported = 0;
  std::printf("\nWhat each drone saw:\n");
  for (const auto& c : group.children()) {
    std::ifstream f(c.log_path);
    std::string line;
    bool any = false;
    while (std::getline(f, line))
      if (line.rfind("summary ", 0) == 0) {
        std::printf("  %s\n", line.substr(8).c_str());
        any = true;
        if (line.find(" container: discovery ") != std::string::npos) {
          ++reported;
          if (line.find("INCOMPLETE") != std::string::npos) ++incomplete;
        }
      }
    const bool ok = c.term_signal == 0 && c.exit_code == 0;
    if (!ok || !any) {
      ++failures;
      std::printf("  %s: %s%s (log: %s)\n", c.name.c_str(), describe_end(c).c_str(), any ? "" : ", no summary",
                  c.log_path.c_str());
    }
  }
  if (incomplete)
    std::printf("\nWARNING: %d of %d containers did not discover every peer of the swarm (see above)\n", incomplete,
                drones);
  else
    std::printf("\nDiscovery: %d of %d containers reported, each knew all %d peers\n", reported, drones, drones - 1);
  std::fflush(stdout);
  if (died || failures) return 1;
  return 0;
}

}  // namespace
}  // namespace swarmsight::runtime

SWARMSIGHT_REGISTER_COMMAND(swarm, "Run N drone containers with one config (bring-up demo)", swarmsight::runtime::run_swarm);
