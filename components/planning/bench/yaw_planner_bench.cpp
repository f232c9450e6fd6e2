// One planning cycle of the yaw planner (issue 4 targets: n = 100 all pairs
// in range <= 0.2 ms, n = 1000 spread out <= 2 ms), against a naive baseline
// that evaluates every pair's full 3×3 relative covariance and sorts all
// candidates, as a straightforward implementation of paper V-A would.
#include <algorithm>
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>

#include "swarmsight/planning/synthetic_swarm.hpp"
#include "swarmsight/planning/yaw_geometry.hpp"
#include "swarmsight/planning/yaw_planner.hpp"

namespace {
using namespace swarmsight;
using namespace swarmsight::planning;

// The workloads live in synthetic_swarm.hpp (shared with `swarmsight experiment scalability`).
using Scenario = synthetic::Swarm;
using synthetic::all_in_range;
using synthetic::spread_out;

void run_cycle(benchmark::State& state, const Scenario& s) {
  YawPlanner sut({}, 1, 1);
  double t = 0.0;
  std::size_t tasks = 0;
  for (auto _ : state) {
    sut.reset();  // every iteration plans from scratch (worst case: all drones free)
    const auto out = sut.plan(t, s.drones, s.P);
    tasks = out.size();
    benchmark::DoNotOptimize(out.data());
    t += 0.1;
  }
  state.counters["tasks"] = double(tasks);
  state.counters["pairs_examined"] = double(sut.last_cycle().pairs_examined);
}

void BM_PlanCycleAllPairsInRange(benchmark::State& state) {
  static std::size_t cached_n = 0;
  static Scenario s;
  const auto n = static_cast<std::size_t>(state.range(0));
  if (cached_n != n) {
    s = all_in_range(n);
    cached_n = n;
  }
  run_cycle(state, s);
}
BENCHMARK(BM_PlanCycleAllPairsInRange)->Arg(4)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_PlanCycleSpreadOut(benchmark::State& state) {
  static const Scenario s = spread_out(1000);
  run_cycle(state, s);
}
BENCHMARK(BM_PlanCycleSpreadOut)->Arg(1000)->Unit(benchmark::kMicrosecond);

// Baseline: every pair, full relative covariance, full sort, then the same
// greedy assignment and yaw computation.
std::size_t naive_cycle(const Scenario& s, const PlannerParams& p, double chi2) {
  const std::size_t n = s.drones.size();
  struct C { double tr; std::size_t i, j; };
  std::vector<C> cand;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const Eigen::Matrix3d R = s.P.block<3, 3>(3 * i, 3 * i) + s.P.block<3, 3>(3 * j, 3 * j) -
                                s.P.block<3, 3>(3 * i, 3 * j) - s.P.block<3, 3>(3 * j, 3 * i);
      const Eigen::Vector3d d = s.drones[j].p_W - s.drones[i].p_W;
      const double dist = d.norm();
      const double sigma = std::sqrt(d.dot(R * d)) / dist;
      if (R.trace() >= p.threshold &&
          dist - std::min(p.range_sigma * sigma, p.range_margin_max) <= p.sensing_range)
        cand.push_back({R.trace(), i, j});
    }
  std::sort(cand.begin(), cand.end(), [](const C& a, const C& b) { return a.tr > b.tr; });
  std::vector<char> busy(n, 0);
  std::size_t tasks = 0;
  for (const C& c : cand) {
    if (busy[c.i] && busy[c.j]) continue;
    const Eigen::Matrix3d R = s.P.block<3, 3>(3 * c.i, 3 * c.i) + s.P.block<3, 3>(3 * c.j, 3 * c.j) -
                              s.P.block<3, 3>(3 * c.i, 3 * c.j) - s.P.block<3, 3>(3 * c.j, 3 * c.i);
    const auto& a = s.drones[c.i];
    const auto& b = s.drones[c.j];
    const auto si = solve_yaw(a.p_W.head<2>(), a.yaw, b.p_W.head<2>(), R.topLeftCorner<2, 2>(), chi2,
                              p.horizontal_fov);
    const auto sj = solve_yaw(b.p_W.head<2>(), b.yaw, a.p_W.head<2>(), R.topLeftCorner<2, 2>(), chi2,
                              p.horizontal_fov);
    const bool i_obs = !busy[c.i] && (busy[c.j] || std::abs(si.delta) <= std::abs(sj.delta));
    busy[i_obs ? c.i : c.j] = 1;
    ++tasks;
  }
  return tasks;
}

void BM_NaivePlanCycleAllPairsInRange(benchmark::State& state) {
  static std::size_t cached_n = 0;
  static Scenario s;
  const auto n = static_cast<std::size_t>(state.range(0));
  if (cached_n != n) {
    s = all_in_range(n);
    cached_n = n;
  }
  const PlannerParams p;
  for (auto _ : state) benchmark::DoNotOptimize(naive_cycle(s, p, 5.991464547107979));
}
BENCHMARK(BM_NaivePlanCycleAllPairsInRange)->Arg(4)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_NaivePlanCycleSpreadOut(benchmark::State& state) {
  static const Scenario s = spread_out(1000);
  const PlannerParams p;
  for (auto _ : state) benchmark::DoNotOptimize(naive_cycle(s, p, 5.991464547107979));
}
BENCHMARK(BM_NaivePlanCycleSpreadOut)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_SolveYaw(benchmark::State& state) {
  const Eigen::Matrix2d C = (Eigen::Matrix2d() << 0.1, 0.03, 0.03, 0.05).finished();
  double yaw = 0.0;
  for (auto _ : state) {
    const auto s = solve_yaw({0, 0}, yaw, {1.0, 2.0}, C, 5.991, 1.396);
    benchmark::DoNotOptimize(s);
    yaw = std::fmod(yaw + 0.37, 3.0);
  }
}
BENCHMARK(BM_SolveYaw);

}  // namespace
