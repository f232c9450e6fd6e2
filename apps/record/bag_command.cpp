// `swarmsight bag info BAG` and `swarmsight bag replay BAG [--config FILE]`
// (docs/recording.md). Exit codes: 0 ok, 1 replay differs more than
// --tolerance from the recorded drift, 2 usage or input error.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <ctime>
#include <iostream>

#include "swarmsight/bag/bag.hpp"
#include "swarmsight/bag/bag_replay.hpp"
#include "swarmsight/apps/cli.hpp"
#include "swarmsight/common/params.hpp"

namespace swarmsight::bag {
namespace {

std::string stamp(int64_t ns) {
  const time_t s = static_cast<time_t>(ns / 1000000000LL);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  char out[96];
  std::snprintf(out, sizeof out, "%s.%09lld UTC (%lld.%09lld)", buf, static_cast<long long>(ns % 1000000000LL),
                static_cast<long long>(ns / 1000000000LL), static_cast<long long>(ns % 1000000000LL));
  return out;
}

// As `ros2 bag info` prints it: from metadata.yaml when the bag has one (its
// counts, duration and topics exactly), else from the files; a disagreement
// between the two, and a file cut short, are noted below the table.
void print_info(const BagReader& r) {
  const BagMetadata files = r.metadata_from_db();
  const BagMetadata& m = r.metadata() ? *r.metadata() : files;
  std::printf("Files:             ");
  for (size_t i = 0; i < r.files().size(); ++i)
    std::printf("%s%s\n", i ? "                   " : "", r.files()[i].c_str());
  std::string storage = r.storage_identifier() + " (";
  if (r.storage_identifier() == kStorageSqlite3) storage += "schema " + std::to_string(r.schema_version()) + ", ";
  storage += r.metadata() ? "metadata.yaml version " + std::to_string(r.metadata()->version) + ")"
                          : std::string("no metadata.yaml: counts from the files)");
  std::printf("Storage id:        %s\n", storage.c_str());
  if (!m.ros_distro.empty()) std::printf("ROS distro:        %s\n", m.ros_distro.c_str());
  std::printf("Duration:          %.9f s\n", static_cast<double>(m.duration_ns) * 1e-9);
  std::printf("Start:             %s\n", stamp(m.starting_time_ns).c_str());
  std::printf("End:               %s\n", stamp(m.starting_time_ns + m.duration_ns).c_str());
  std::printf("Messages:          %llu\n", static_cast<unsigned long long>(m.message_count));
  std::printf("Topic information:\n");
  for (const auto& t : m.topics)
    std::printf("  Topic: %-28s | Type: %-38s | Count: %-7llu | Serialization Format: %s\n", t.topic.name.c_str(),
                t.topic.type.c_str(), static_cast<unsigned long long>(t.message_count),
                t.topic.serialization_format.c_str());
  if (r.metadata()) {
    if (files.message_count != m.message_count)
      std::printf("Note: metadata.yaml says %llu message(s), the files hold %llu\n",
                  static_cast<unsigned long long>(m.message_count),
                  static_cast<unsigned long long>(files.message_count));
    for (const auto& t : m.topics) {
      uint64_t n = 0;
      for (const auto& f : files.topics)
        if (f.topic.name == t.topic.name) n = f.message_count;
      if (n != t.message_count)
        std::printf("Note: %s: metadata.yaml says %llu, the files hold %llu\n", t.topic.name.c_str(),
                    static_cast<unsigned long long>(t.message_count), static_cast<unsigned long long>(n));
    }
  }
  for (const auto& f : r.incomplete_files()) std::printf("Note: %s (read up to its last complete chunk)\n", f.c_str());
}

int run_bag(int argc, char** argv) {
  CLI::App app{"Inspect a rosbag2 bag (sqlite3 or MCAP storage), or re-run the drift filter on one", argv[0]};
  app.require_subcommand(1);
  std::string bag_path, config;
  bool json = false;
  double tolerance = -1.0;
  auto* info = app.add_subcommand("info", "topics, counts, time range (like `ros2 bag info`)");
  info->add_option("bag", bag_path, "bag folder, .db3 or .mcap file")->required();
  auto* replay = app.add_subcommand(
      "replay", "re-run the drift filter on /swarm/states and /swarm/detections; compare with /swarm/drift");
  replay->add_option("bag", bag_path, "bag folder, .db3 or .mcap file")->required();
  replay->add_option("--config", config,
                     "container config (its drift_estimator params) or a YAML map of drift_estimator params");
  replay->add_flag("--json", json, "print one JSON object instead of the table");
  replay->add_option("--tolerance", tolerance,
                     "exit 1 if the final replayed drift differs from the recorded one by more than this [m]");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    const BagReader reader(bag_path);
    if (*info) {
      print_info(reader);
      return 0;
    }
    const BagReplayParams p = config.empty() ? BagReplayParams{} : load_replay_params(config);
    const BagReplayResult r = replay_bag(reader, p);
    if (json) {
      std::cout << r.to_json().dump() << "\n";
    } else {
      std::printf("replayed %llu state(s), %llu detection frame(s): %llu update(s) applied\n",
                  static_cast<unsigned long long>(r.states), static_cast<unsigned long long>(r.detection_frames),
                  static_cast<unsigned long long>(r.updates_applied));
      for (const auto& [why, n] : r.drops)
        std::printf("  dropped %-18s %llu\n", why.c_str(), static_cast<unsigned long long>(n));
      std::printf("drone  drift x [m]  drift y [m]  drift z [m]  sigma x/y/z [m]%s\n",
                  r.comparison ? "              recorded x/y/z [m]" : "");
      for (uint32_t id : r.drones) {
        const auto& x = r.drift.at(id);
        const auto& P = r.drift_covariance.at(id);
        std::printf("%5u  %11.4f  %11.4f  %11.4f  %.3f/%.3f/%.3f", id, x.x(), x.y(), x.z(), std::sqrt(P(0, 0)),
                    std::sqrt(P(1, 1)), std::sqrt(P(2, 2)));
        if (r.comparison) {
          auto it = r.comparison->final_recorded.find(id);
          if (it != r.comparison->final_recorded.end())
            std::printf("    %.4f/%.4f/%.4f", it->second.x(), it->second.y(), it->second.z());
          else
            std::printf("    (not in the recorded estimate)");
        }
        std::printf("\n");
      }
      if (r.comparison)
        std::printf(
            "recorded /swarm/drift: %llu estimate(s); final max |replay - recorded| = %.3g m, "
            "largest over the bag = %.3g m\n",
            static_cast<unsigned long long>(r.comparison->recorded_estimates), r.comparison->final_max_abs_diff,
            r.comparison->max_abs_diff);
      else
        std::printf("the bag has no /swarm/drift to compare with\n");
      if (r.undecodable)
        std::printf("%llu message(s) did not deserialize (skipped)\n", static_cast<unsigned long long>(r.undecodable));
    }
    if (tolerance >= 0.0) {
      if (!r.comparison) {
        std::fprintf(stderr, "swarmsight bag replay: --tolerance given but the bag has no /swarm/drift\n");
        return 1;
      }
      if (r.comparison->final_max_abs_diff > tolerance) {
        std::fprintf(stderr, "swarmsight bag replay: final drift differs by %.3g m > tolerance %.3g m\n",
                     r.comparison->final_max_abs_diff, tolerance);
        return 1;
      }
    }
  } catch (const BagError& e) {
    std::fprintf(stderr, "swarmsight bag: %s\n", e.what());
    return 2;
  } catch (const params::ParamError& e) {
    std::fprintf(stderr, "swarmsight bag: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    // Anything else a hostile file can provoke (filesystem, yaml-cpp, CDR
    // errors): still a clear input error, never std::terminate (SIGABRT).
    std::fprintf(stderr, "swarmsight bag: %s: %s\n", bag_path.c_str(), e.what());
    return 2;
  }
  return 0;
}

}  // namespace
}  // namespace swarmsight::bag

SWARMSIGHT_REGISTER_COMMAND(bag, "Inspect a rosbag2 bag (info) or re-run the drift filter on it (replay)",
                            swarmsight::bag::run_bag);
