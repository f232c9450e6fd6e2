// Drift filter update/propagation vs the dense textbook update (the baseline
// to beat), at n = 4 … 1000 drones, in one binary run:
//   build-filter/bin/swarmsight_bench --benchmark_filter=Drift
#include <random>

#include <benchmark/benchmark.h>

#include "swarmsight/estimation/dense_reference_filter.hpp"
#include "swarmsight/estimation/drift_filter.hpp"
#include "swarmsight/estimation/synthetic_filter.hpp"

namespace {

using swarmsight::estimation::DenseReferenceFilter;
using swarmsight::estimation::DriftFilter;
using swarmsight::estimation::DriftFilterParams;
using swarmsight::estimation::RelativeMeasurement;
using swarmsight::estimation::UpdateOutcome;

// Workloads shared with `swarmsight experiment scalability` (synthetic_filter.hpp).
using swarmsight::estimation::synthetic::consistent_measurement;
DriftFilter make_filter(int n) { return swarmsight::estimation::synthetic::correlated_filter(n); }

void BM_DriftFilterUpdate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  DriftFilter f = make_filter(n);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, n - 1);
  int applied = 0;
  for (auto _ : state) {
    const auto i = static_cast<std::uint32_t>(pick(rng));
    auto j = static_cast<std::uint32_t>(pick(rng));
    if (j == i) j = (i + 1) % static_cast<std::uint32_t>(n);
    // O(1) next to the update; kept in the timed loop (Pause/ResumeTiming
    // would cost more than the update at small n).
    const RelativeMeasurement m = consistent_measurement(f, i, j);
    applied += f.update(m).outcome == UpdateOutcome::kOk;
  }
  if (applied != static_cast<int>(state.iterations())) state.SkipWithError("an update was not applied");
  state.counters["n"] = n;
}
BENCHMARK(BM_DriftFilterUpdate)->Arg(4)->Arg(10)->Arg(30)->Arg(100)->Arg(300)->Arg(1000)
    ->Unit(benchmark::kMicrosecond);

void BM_DriftFilterPropagate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  DriftFilter f = make_filter(n);
  double t = 2.0;
  const auto id = static_cast<std::uint32_t>(n / 2);
  Eigen::Vector3d p(10.0, 0.0, 0.0);
  for (auto _ : state) {
    t += 0.005;
    p.x() += 0.01;
    benchmark::DoNotOptimize(f.propagate(id, t, p));
  }
  state.counters["n"] = n;
}
BENCHMARK(BM_DriftFilterPropagate)->Arg(4)->Arg(10)->Arg(30)->Arg(100)->Arg(300)->Arg(1000)
    ->Unit(benchmark::kNanosecond);

// Baseline: the textbook dense update with explicit H (K·H·P is O(n³)).
// Stopped at n = 300 (~0.1 s per update there); n = 1000 would take seconds
// per iteration.
void BM_DriftDenseTextbookUpdate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const DriftFilter f = make_filter(n);
  DenseReferenceFilter dense(Eigen::Vector3d(0.004, 0.004, 0.001), Eigen::Vector3d(1e-5, 1e-5, 1e-6),
                             1e300);
  for (int k = 0; k < n; ++k) dense.add_drone(static_cast<std::uint32_t>(k), 0.0);
  dense.mutable_covariance() = f.covariance();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, n - 1);
  const Eigen::Matrix3d N = 0.01 * Eigen::Matrix3d::Identity();
  for (auto _ : state) {
    const auto i = static_cast<std::uint32_t>(pick(rng));
    auto j = static_cast<std::uint32_t>(pick(rng));
    if (j == i) j = (i + 1) % static_cast<std::uint32_t>(n);
    benchmark::DoNotOptimize(dense.update(i, j, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(),
                                          Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d(1.0, 0.0, 0.0), N));
  }
  state.counters["n"] = n;
}
BENCHMARK(BM_DriftDenseTextbookUpdate)->Arg(4)->Arg(10)->Arg(30)->Arg(100)->Arg(300)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
