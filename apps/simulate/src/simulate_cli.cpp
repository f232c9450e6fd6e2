// `swarmsight simulate`: the in-process closed loop from the command line.
#include <cstdio>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "swarmsight/apps/cli.hpp"
#include "swarmsight/closed_loop/closed_loop.hpp"
#include "swarmsight/common/params.hpp"

namespace swarmsight::closed_loop {

int simulate_main(int argc, char** argv) {
  CLI::App app{"Fly a scenario in process with the real filter, planner and executor and write the report"};
  std::string file, mode = "all", out_dir = "out/simulate", fidelity;
  long long seed = -1;
  double distance = 0.0;
  app.add_option("file", file, "scenario YAML file")->required();
  app.add_option("--mode", mode, "active|passive|vio|omni|all (all = the four)")
      ->check(CLI::IsMember({"active", "passive", "vio", "omni", "all"}));
  app.add_option("--fidelity", fidelity, "override the scenario's fidelity (realistic|ideal)")
      ->check(CLI::IsMember({"realistic", "ideal"}));
  app.add_option("--seed", seed, "override the scenario seed");
  app.add_option("--distance", distance, "override flight.distance [m]");
  app.add_option("--out", out_dir, "report directory");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return cli::run_reporting_errors([&] {
    sim::Scenario s = sim::load_scenario_file(file);
    if (seed >= 0) s.header.seed = seed;
    if (distance > 0.0) s.flight.distance = distance;
    if (!fidelity.empty()) s.header.fidelity = fidelity;
    std::vector<Mode> modes;
    if (mode == "all")
      modes = {Mode::kVio, Mode::kPassive, Mode::kActive, Mode::kOmni};
    else
      modes = {mode_from_string(mode)};
    const SimulateResult r = simulate(s, modes, out_dir);
    for (const auto& w : r.files.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    for (const auto& m : r.input.modes)
      std::printf("%-8s final RPE (paper) %.3f m, mean %.3f m, collisions %d\n", m.mode.c_str(),
                  m.summary.rpe_paper_final, m.summary.rpe_paper_mean, m.summary.collisions());
    std::printf("report in %s\n", out_dir.c_str());
    return 0;
  });
}

}  // namespace swarmsight::closed_loop
