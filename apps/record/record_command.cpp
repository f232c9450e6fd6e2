// `swarmsight record`: records swarm topics to a rosbag2 bag until SIGINT/SIGTERM
// or --duration (bridge/record/include/swarmsight/bag/recorder.hpp).
// Exit codes: 0 ok, 1 runtime error, 2 usage or config error.
#include <signal.h>
#include <time.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "swarmsight/bag/recorder.hpp"
#include "swarmsight/apps/cli.hpp"

namespace swarmsight::bag {
namespace {

std::vector<std::string> split(const std::vector<std::string>& items) {
  std::vector<std::string> out;
  for (const auto& it : items) {
    std::stringstream ss(it);
    for (std::string s; std::getline(ss, s, ',');)
      if (!s.empty()) out.push_back(s);
  }
  return out;
}

std::string progress(double t, const Recorder& r) {
  std::ostringstream s;
  s << "[record] " << static_cast<int>(t) << " s, " << r.total() << " msgs:";
  for (const auto& [name, n] : r.counts()) s << " " << name << " " << n;
  return s.str();
}

int run_record(int argc, char** argv) {
  CLI::App app{
      "Record swarm topics into a rosbag2 bag (MCAP by default, or sqlite3; metadata.yaml; CDR payloads as\n"
      "on the wire), readable by `ros2 bag info/play`, Foxglove and `swarmsight bag`. Stops on SIGINT/SIGTERM or "
      "after\n"
      "--duration and then writes metadata.yaml. Default topics: /swarm/states, /swarm/detections,\n"
      "/swarm/observation_tasks, /swarm/task_status, /swarm/drift, /swarm/leader, /drone_*/odometry.",
      argv[0]};
  std::string out, config;
  std::vector<std::string> topics_raw;
  std::vector<uint32_t> drones;
  double duration = 0.0;
  int domain = -1;
  uint32_t id = 0;
  bool quiet = false;
  app.add_option("-o,--out", out, "bag folder to create (must not exist or be empty)")->required();
  std::string storage = kStorageMcap;
  app.add_option("-s,--storage", storage,
                 "mcap (default: zstd chunks with message definitions, metadata version 9, as Jazzy) or sqlite3 "
                 "(schema 3, metadata version 5, as Humble)")
      ->check(CLI::IsMember({kStorageMcap, kStorageSqlite3}));
  app.add_option("--topics", topics_raw,
                 "ROS topic names or globs, comma separated ('/swarm/*', '/drone_*/odometry', '*' = all); "
                 "replaces the default list");
  app.add_option("--drones", drones, "also record /drone_<id>/odometry of these ids (from the start)")->delimiter(',');
  app.add_option("--duration", duration, "stop after this many seconds (0 = until a signal)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--config", config,
                 "container config whose dds: block (transport, discovery, security) the recorder uses");
  app.add_option("--domain", domain, "DDS domain id (overrides the config and SWARMSIGHT_DOMAIN_ID)")
      ->check(CLI::Range(0, 232));
  app.add_option("--id", id, "participant id announced in USER_DATA, {id} in security paths (default 0)");
  app.add_flag("-q,--quiet", quiet, "no progress line");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);  // before any DDS thread exists

  RecorderOptions opts;
  opts.out = out;
  opts.storage = storage;
  opts.topics = split(topics_raw);
  opts.drones = drones;
  opts.id = id;
  try {
    if (!config.empty()) {
      YAML::Node root;
      try {
        root = YAML::LoadFile(config);
      } catch (const YAML::Exception& e) {
        throw params::ParamError(config + ": invalid YAML: " + e.what());
      }
      opts.dds = params::load<runtime::DdsConfig>(root["dds"], config + ": dds");
    }
    if (domain >= 0) opts.dds.domain_id = domain, setenv("SWARMSIGHT_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarmsight record: %s\n", e.what());
    return 2;
  }

  try {
    Recorder rec(opts);
    std::fprintf(stderr, "swarmsight record: recording into %s (domain %d)\n", rec.dir().c_str(),
                 runtime::effective_domain_id(opts.dds));
    const bool tty = isatty(STDERR_FILENO);
    const auto start = std::chrono::steady_clock::now();
    int sig = 0;
    while (true) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      double wait = 1.0;
      if (duration > 0.0) {
        if (t >= duration) break;
        wait = std::min(wait, duration - t);
      }
      timespec ts{static_cast<time_t>(wait), static_cast<long>((wait - static_cast<long>(wait)) * 1e9)};
      sig = sigtimedwait(&stop_signals, nullptr, &ts);
      if (sig > 0) break;
      rec.poll();
      if (!quiet) {
        const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, tty ? "\r%s\x1b[K" : "%s\n", progress(now, rec).c_str());
      }
    }
    const BagMetadata m = rec.stop();
    if (!quiet && tty) std::fprintf(stderr, "\n");
    std::fprintf(stderr, "swarmsight record: %s%s: %llu message(s) on %zu topic(s), %.1f s\n", rec.dir().c_str(),
                 sig > 0 ? (sig == SIGINT ? " (SIGINT)" : " (SIGTERM)") : "",
                 static_cast<unsigned long long>(m.message_count), m.topics.size(),
                 static_cast<double>(m.duration_ns) * 1e-9);
    for (const auto& t : m.topics)
      std::fprintf(stderr, "  %-28s %-38s %llu\n", t.topic.name.c_str(), t.topic.type.c_str(),
                   static_cast<unsigned long long>(t.message_count));
  } catch (const params::ParamError& e) {
    std::fprintf(stderr, "swarmsight record: %s\n", e.what());
    return 2;
  } catch (const BagError& e) {  // the --out folder is not usable
    std::fprintf(stderr, "swarmsight record: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarmsight record: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace swarmsight::bag

SWARMSIGHT_REGISTER_COMMAND(record, "Record swarm topics into a rosbag2 bag (MCAP or sqlite3 + metadata.yaml)",
                            swarmsight::bag::run_record);
