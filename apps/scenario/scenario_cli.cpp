#include "scenario_cli.hpp"

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "swarmsight/apps/cli.hpp"
#include "swarmsight/sim/flight_runner.hpp"
#include "swarmsight/sim/report.hpp"
#include "swarmsight/sim/scenario.hpp"

namespace swarmsight::sim {

int scenario_main(int argc, char** argv) {
  CLI::App app{"Scenario files: check them, list their parameters, fly one on raw VIO"};
  app.require_subcommand(1);

  std::vector<std::string> check_files;
  auto* check = app.add_subcommand("check", "Load and validate scenario files; print a summary of each");
  check->add_option("files", check_files, "scenario YAML files")->required();

  auto* params_cmd = app.add_subcommand("params", "Print every scenario parameter as markdown tables");

  std::string fly_file, out_dir = "out/vio";
  std::int64_t seed = -1;
  double distance = -1.0;
  auto* fly = app.add_subcommand("fly", "Fly a scenario in process on raw VIO (no correction) and write the report");
  fly->add_option("file", fly_file, "scenario YAML file")->required();
  fly->add_option("--seed", seed, "override the scenario seed");
  fly->add_option("--distance", distance, "override flight.distance [m]");
  fly->add_option("--out", out_dir, "report directory");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  return cli::run_reporting_errors([&] {
    if (check->parsed()) {
      for (const auto& f : check_files) {
        const Scenario s = load_scenario_file(f);
        std::printf("%s: ok: '%s', %d drones, %s formation %.2f m, %.0f m at %.2f m/s, %zu trees, VIO %.0f Hz, "
                    "seed %lld\n",
                    f.c_str(), s.name().c_str(), s.drones(), s.formation.shape.c_str(), s.formation.spacing,
                    s.flight.distance, s.flight.speed, static_cast<std::size_t>(s.forest.trees), s.vio.rate_hz,
                    static_cast<long long>(s.header.seed));
      }
      return 0;
    }
    if (params_cmd->parsed()) {
      std::printf("%s", scenario_parameter_tables().c_str());
      return 0;
    }
    Scenario s = load_scenario_file(fly_file);
    if (seed >= 0) s.header.seed = seed;
    if (distance > 0.0) s.flight.distance = distance;
    SimWorld world(s);
    ModeReport vio = run_flight(world, "vio");
    ReportInput in;
    in.scenario = s.name();
    in.drones = s.drones();
    in.seed = s.header.seed;
    in.duration_s = world.time();
    in.distance_m = world.reference().s;
    in.forest = &world.forest();
    in.modes.push_back(std::move(vio));
    const ReportFiles files = write_report(out_dir, in);
    for (const auto& w : files.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    const auto& m = in.modes.front().summary;
    std::printf("%s: %.1f s, %.1f m, final RPE (paper) %.3f m, per pair %.3f m, collisions %d; report in %s\n",
                s.name().c_str(), in.duration_s, in.distance_m, m.rpe_paper_final, m.rpe_pair_mean_final,
                m.collisions(), out_dir.c_str());
    return 0;
  });
}

}  // namespace swarmsight::sim
