// `swarmsight replay TRACE.jsonl [--config FILE]`: a thin wrapper around
// estimation::replay (replay.hpp). `swarmsight replay --bag DIR` hands over to
// `swarmsight bag replay` (bridge/record). Exit codes: 0 ok, 2 usage or input error.
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include "swarmsight/apps/cli.hpp"
#include "swarmsight/estimation/replay.hpp"

namespace {

int run_replay(int argc, char** argv) {
  CLI::App app{"Re-run the drift filter on a JSONL trace; prints one JSON object on stdout", "swarmsight replay"};
  std::string trace_path;
  std::string config_path;
  std::string bag_path;
  app.add_option("trace", trace_path, "trace file (JSON lines: config, odometry, detection)");
  app.add_option("--config", config_path, "YAML file with drift filter parameters (DriftFilterParams keys)");
  app.add_option("--bag", bag_path,
                 "re-run the filter on a rosbag2 bag instead: the same as `swarmsight bag replay BAG --json` "
                 "(--config as there: a container config or drift_estimator params; docs/recording.md)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << "swarmsight replay: " << e.what() << "\n" << app.help();
    return 2;
  }

  if (!bag_path.empty()) {
    // The bag reader lives in bridge/record (it needs DDS types); it registers `bag`.
    const auto it = swarmsight::cli::registry().find("bag");
    if (it == swarmsight::cli::registry().end()) {
      std::cerr << "swarmsight replay: --bag: this build has no bag support (SWARMSIGHT_WITH_DDS=OFF)\n";
      return 2;
    }
    std::vector<std::string> args = {"swarmsight bag", "replay", bag_path, "--json"};
    if (!config_path.empty()) args.insert(args.end(), {"--config", config_path});
    std::vector<char*> av;
    for (auto& a : args) av.push_back(a.data());
    return it->second.run(static_cast<int>(av.size()), av.data());
  }
  if (trace_path.empty()) {
    std::cerr << "swarmsight replay: a trace file or --bag is required\n" << app.help();
    return 2;
  }

  YAML::Node config;
  if (!config_path.empty()) {
    try {
      config = YAML::LoadFile(config_path);
    } catch (const std::exception& e) {
      std::cerr << "swarmsight replay: cannot read config " << config_path << ": " << e.what() << "\n";
      return 2;
    }
  }
  std::ifstream trace(trace_path);
  if (!trace) {
    std::cerr << "swarmsight replay: cannot open trace " << trace_path << "\n";
    return 2;
  }
  const auto res = swarmsight::estimation::replay(
      trace, config, config_path.empty() ? std::string("replay defaults") : "config " + config_path);
  if (res.error) {
    std::cerr << "swarmsight replay: " << trace_path << ": " << res.error->to_string() << "\n";
    return 2;
  }
  std::cout << res.output->to_json().dump() << "\n";
  return 0;
}

}  // namespace

SWARMSIGHT_REGISTER_COMMAND(replay, "Re-run the drift filter on a JSONL trace (prints JSON)", run_replay);
