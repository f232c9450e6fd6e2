// World simulator costs: one second of sim time for line4 and swarm100, the
// metrics of 100 drones, and the x-sorted forest query against a brute-force
// scan of every tree (the baseline it beats).
#include <benchmark/benchmark.h>

#include <cmath>

#include "swarmsight/sim/metrics.hpp"
#include "swarmsight/sim/sim_world.hpp"

namespace swarmsight::sim {
namespace {

Scenario scenario_file(const char* name) {
  return load_scenario_file(std::string(SWARMSIGHT_BENCH_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
}

void BM_SimWorldOneSecond(benchmark::State& state, const char* name) {
  const Scenario s = scenario_file(name);
  SimWorld world(s);
  for (auto _ : state) {
    world.step(1.0);
    benchmark::DoNotOptimize(world.truth(0).p_WB);
  }
  state.counters["drones"] = static_cast<double>(world.num_drones());
  state.counters["realtime_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_SimWorldOneSecond, line4, "line4")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SimWorldOneSecond, swarm100, "swarm100")->Unit(benchmark::kMillisecond);

void BM_MetricsAdd100(benchmark::State& state) {
  const Scenario s = scenario_file("swarm100");
  SimWorld world(s);
  world.step(1.0);
  MetricsAccumulator m(world.controller().offsets(), 0.5, 0.15, &world.forest(), false);
  const auto x = world.true_positions(), x_hat = world.vio_positions();
  double t = 0.0;
  for (auto _ : state) benchmark::DoNotOptimize(m.add(t += 0.1, x, x_hat));
}
BENCHMARK(BM_MetricsAdd100)->Unit(benchmark::kMicrosecond);

const Forest& bench_forest() {
  static const Forest f = generate_forest(ForestParams{}, 1);
  return f;
}

void BM_ForestContactSorted(benchmark::State& state) {
  const Forest& f = bench_forest();
  double x = 0.0;
  for (auto _ : state) {
    x = x > 100.0 ? 0.0 : x + 0.37;
    benchmark::DoNotOptimize(f.contact({x, 4.6, 1.5}, 0.15));
  }
}
BENCHMARK(BM_ForestContactSorted);

void BM_ForestContactBruteForce(benchmark::State& state) {
  const Forest& f = bench_forest();
  double x = 0.0;
  for (auto _ : state) {
    x = x > 100.0 ? 0.0 : x + 0.37;
    int hit = -1;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const Tree& t = f.trees()[i];
      if (std::hypot(x - t.x, 4.6 - t.y) < t.radius + 0.15 && 1.5 <= t.height) hit = static_cast<int>(i);
    }
    benchmark::DoNotOptimize(hit);
  }
}
BENCHMARK(BM_ForestContactBruteForce);

}  // namespace
}  // namespace swarmsight::sim
