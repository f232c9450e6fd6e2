// `swarmsight experiment robustness|scalability|seeds|threshold`.
#include <cstdio>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "swarmsight/common/params.hpp"
#include "swarmsight/experiments/experiments.hpp"
#include "swarmsight/sim/scenario.hpp"

namespace swarmsight::experiments {
namespace {

std::vector<std::int64_t> seed_range(int first, int count) {
  std::vector<std::int64_t> s;
  for (int k = 0; k < count; ++k) s.push_back(first + k);
  return s;
}

void print_warnings(const std::vector<std::string>& w) {
  for (const auto& s : w) std::fprintf(stderr, "warning: %s\n", s.c_str());
}

}  // namespace

int experiment_main(int argc, char** argv) {
  CLI::App app{"The paper's experiments and parameter studies, flown in process with the real filter, planner and\n"
               "executor (like `swarmsight simulate`). Results (JSON, CSV, markdown, PNG) go to --out.\n"
               "How each figure is reproduced: docs/experiments.md."};
  app.require_subcommand(1);
  std::string scenario_file = "config/scenarios/line4.yaml", out_dir;
  double distance = 0.0;
  int first_seed = 1, seeds = 3;

  auto* rob = app.add_subcommand("robustness", "final RPE over a sigma_v x sigma_d grid (paper Fig. robustness)");
  RobustnessOptions ro;
  rob->add_option("--scenario", scenario_file, "4-drone scenario YAML")->check(CLI::ExistingFile);
  rob->add_option("--sigma-v", ro.sigma_v, "VIO white position noise values [m]")->delimiter(',');
  rob->add_option("--sigma-d", ro.sigma_d, "detection noise values [m]")->delimiter(',');
  rob->add_option("--turn-drift", ro.turn_drift, "also sweep realism.vio_turn_drift over these values [m/rad]")
      ->delimiter(',');
  rob->add_option("--first-seed", first_seed, "first seed");
  rob->add_option("--seeds", seeds, "seeds per cell")->check(CLI::Range(1, 1000));
  rob->add_option("--distance", distance, "override flight distance [m]");
  bool no_vio = false;
  rob->add_flag("--no-vio", no_vio, "skip the uncorrected baseline column");
  rob->add_option("--out", out_dir, "output folder (default out/experiments/robustness)");

  auto* sca = app.add_subcommand("scalability", "filter and planner time against n (paper Fig. compute time)");
  ScalabilityOptions so;
  sca->add_option("--sizes", so.sizes, "swarm sizes")->delimiter(',');
  sca->add_option("--dense-max", so.dense_max_n, "largest n for the dense O(n^3) baseline");
  sca->add_option("--min-time", so.min_time_s, "seconds spent per measurement")->check(CLI::PositiveNumber);
  sca->add_option("--out", out_dir, "output folder (default out/experiments/scalability)");

  auto* see = app.add_subcommand("seeds", "vio / passive / active / omni over many seeds (issues 6 and 14)");
  double threshold = 0.0;
  bool no_passive = false;
  see->add_option("--scenario", scenario_file, "scenario YAML")->check(CLI::ExistingFile);
  see->add_option("--first-seed", first_seed, "first seed");
  see->add_option("--seeds", seeds, "number of seeds")->check(CLI::Range(1, 10000));
  see->add_option("--threshold", threshold, "planner tr_ij threshold [m^2] (default: the planner's)");
  see->add_flag("--no-passive", no_passive, "skip the passive and omni flights");
  std::string fidelity;
  for (auto* sub : {rob, see}) {
    sub->add_option("--fidelity", fidelity, "override the scenario's fidelity (realistic|ideal)")
        ->check(CLI::IsMember({"realistic", "ideal"}));
  }
  see->add_option("--distance", distance, "override flight distance [m]");
  see->add_option("--out", out_dir, "output folder (default out/experiments/seeds)");

  auto* thr = app.add_subcommand("threshold", "planner threshold against final RPE (how the default was chosen)");
  std::vector<double> thresholds{0.05, 0.1, 0.2, 0.4, 0.8};
  thr->add_option("--scenario", scenario_file, "scenario YAML")->check(CLI::ExistingFile);
  thr->add_option("--values", thresholds, "thresholds [m^2]")->delimiter(',');
  thr->add_option("--first-seed", first_seed, "first seed");
  thr->add_option("--seeds", seeds, "seeds per threshold")->check(CLI::Range(1, 10000));
  thr->add_option("--distance", distance, "override flight distance [m]");
  thr->add_option("--out", out_dir, "output folder (default out/experiments/threshold)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (sca->parsed()) {
      if (out_dir.empty()) out_dir = "out/experiments/scalability";
      const ScalabilityResult r = run_scalability(so);
      print_warnings(write_scalability(out_dir, r));
      std::printf("%s\nresults in %s (scalability.png, .md, .json)\n", scalability_markdown(r).c_str(),
                  out_dir.c_str());
      return 0;
    }
    sim::Scenario base = sim::load_scenario_file(scenario_file);
    if (!fidelity.empty()) base.header.fidelity = fidelity;
    if (rob->parsed()) {
      if (out_dir.empty()) out_dir = "out/experiments/robustness";
      ro.seeds = seed_range(first_seed, seeds);
      ro.distance = distance;
      ro.with_vio_baseline = !no_vio;
      const RobustnessResult r = run_robustness(base, ro);
      print_warnings(write_robustness(out_dir, r));
      std::printf("%s\nresults in %s (robustness.png, .md, .csv, .json)\n", robustness_markdown(r).c_str(),
                  out_dir.c_str());
    } else if (see->parsed()) {
      if (out_dir.empty()) out_dir = "out/experiments/seeds";
      const SeedStudy s = run_seeds(base, seed_range(first_seed, seeds), threshold, !no_passive, distance);
      print_warnings(write_seeds(out_dir, s));
      std::printf("%s\nresults in %s (seeds.png, .md, .json)\n", seeds_markdown(s).c_str(), out_dir.c_str());
    } else if (thr->parsed()) {
      if (out_dir.empty()) out_dir = "out/experiments/threshold";
      const ThresholdStudy t = run_threshold(base, thresholds, seed_range(first_seed, seeds), distance);
      print_warnings(write_threshold(out_dir, t));
      std::printf("%s\nresults in %s (threshold.png, .md, .json)\n", threshold_markdown(t).c_str(), out_dir.c_str());
    }
    return 0;
  } catch (const params::ParamError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace swarmsight::experiments
