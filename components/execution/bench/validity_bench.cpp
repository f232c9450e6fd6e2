// Safety and visibility checks of the observation executor on a realistic
// forest known map (~75 trees in 100 m × 25 m, as in the authors' runs),
// built through the real depth-insert path from rendered depth images; and
// the depth insert itself. Baselines in the same run: OctoMap's castRay for
// visibility, and a safety sweep that checks every sample's neighbourhood.
#include <cmath>
#include <limits>
#include <random>

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include "swarmsight/execution/validity_checks.hpp"
#include "swarmsight/mapping/known_map.hpp"

namespace {
using namespace swarmsight;
using namespace swarmsight::execution;

struct Tree {
  double x, y, r;
};

struct Forest {
  std::vector<Tree> trees;
  mapping::PinholeIntrinsics K{381.4, 381.4, 320.0, 240.0};  // 640×480, 80° horizontal FoV
  int width = 640, height = 480;

  Forest() {
    std::mt19937 rng(75);
    std::uniform_real_distribution<double> X(0.0, 100.0), Y(-12.5, 12.5), R(0.15, 0.35);
    while (trees.size() < 75) {
      const double y = Y(rng);
      if (std::abs(y) < 1.5) continue;  // the flight corridor
      trees.push_back({X(rng), y, R(rng)});
    }
  }

  static Eigen::Matrix3d R_WC(double yaw) {
    // Optical frame (z forward, x right, y down) of a level camera at `yaw`.
    const Eigen::Vector3d fwd(std::cos(yaw), std::sin(yaw), 0.0);
    const Eigen::Vector3d right(std::sin(yaw), -std::cos(yaw), 0.0);
    Eigen::Matrix3d R;
    R.col(0) = right;
    R.col(1) = Eigen::Vector3d(0, 0, -1);
    R.col(2) = fwd;
    return R;
  }

  // z-depth image: trees (vertical cylinders up to 6 m) and the ground; rays
  // that hit nothing within 20 m return 20 m (beyond max_range: free space).
  cv::Mat render(const Eigen::Vector3d& p_WC, double yaw) const {
    cv::Mat depth(height, width, CV_32FC1);
    const Eigen::Matrix3d R = R_WC(yaw);
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        const Eigen::Vector3d d = R * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        double t_best = 20.0;
        if (d.z() < 0.0) t_best = std::min(t_best, -p_WC.z() / d.z());
        const double a = d.x() * d.x() + d.y() * d.y();
        for (const Tree& tr : trees) {
          const double ox = p_WC.x() - tr.x, oy = p_WC.y() - tr.y;
          const double b = ox * d.x() + oy * d.y();
          const double c = ox * ox + oy * oy - tr.r * tr.r;
          const double disc = b * b - a * c;
          if (disc < 0.0 || a == 0.0) continue;
          const double t = (-b - std::sqrt(disc)) / a;
          if (t > 0.0 && t < t_best && p_WC.z() + t * d.z() <= 6.0) t_best = t;
        }
        depth.at<float>(v, u) = static_cast<float>(t_best);  // d has unit z in C: t is z-depth
      }
    return depth;
  }
};

const Forest& forest() {
  static const Forest f;
  return f;
}

// The drone flew the corridor from x = 0 to x = 50 looking ahead, one frame
// per metre: the known map reaches ~8 m (max_range) beyond x = 50.
const mapping::KnownMap& forest_map() {
  static const mapping::KnownMap map = [] {
    mapping::KnownMap m;
    for (int k = 0; k <= 50; ++k) {
      const Eigen::Vector3d p(double(k), 0.3 * std::sin(0.2 * k), 1.5);
      const double yaw = 0.15 * std::sin(0.3 * k);
      m.insert_depth(forest().render(p, yaw), forest().K, Forest::R_WC(yaw), p);
    }
    return m;
  }();
  return map;
}

DroneState drone_at_50() {
  DroneState s;
  s.p_W = {50.0, 0.3 * std::sin(10.0), 1.5};
  s.v_W = {1.0, 0.0, 0.0};
  return s;
}

// 5 s ahead at 1 m/s, 20 Hz samples, a gentle weave inside the corridor.
Trajectory trajectory_ahead() {
  Trajectory tr;
  for (int k = 1; k <= 100; ++k) {
    const double t = 0.05 * k;
    tr.push_back({t, {50.0 + t, 0.3 * std::sin(10.0) + 0.2 * std::sin(t), 1.5}, {1.0, 0.2 * std::cos(t), 0.0}});
  }
  return tr;
}

void BM_KnownMapInsertDepthForest(benchmark::State& state) {
  mapping::KnownMapParams p;
  p.pixel_stride = static_cast<int>(state.range(0));
  p.max_range = static_cast<double>(state.range(1));
  mapping::KnownMap m(p);
  const Eigen::Vector3d p_WC(50.0, 0.0, 1.5);
  const cv::Mat depth = forest().render(p_WC, 0.0);
  for (auto _ : state) {
    const auto r = m.insert_depth(depth, forest().K, Forest::R_WC(0.0), p_WC);
    benchmark::DoNotOptimize(r.points_inserted);
  }
  state.counters["leaves"] = double(m.leaf_count());
}
// Args: pixel stride, max range [m].
BENCHMARK(BM_KnownMapInsertDepthForest)
    ->Args({4, 8})
    ->Args({8, 8})
    ->Args({8, 6})
    ->Args({16, 8})
    ->Unit(benchmark::kMillisecond);

void BM_SafetyCheckForest(benchmark::State& state) {
  const auto& map = forest_map();
  const DroneState s = drone_at_50();
  const Trajectory tr = trajectory_ahead();
  const ExecutorParams p;
  SafetyResult r;
  for (auto _ : state) {
    r = check_safety(0.0, blind_time(0.0, 1.2, 1.5, p), s, tr, map, p);
    benchmark::DoNotOptimize(r);
  }
  state.counters["t_out"] = r.t_out;
  state.counters["ok"] = r.ok;
}
BENCHMARK(BM_SafetyCheckForest)->Unit(benchmark::kMicrosecond);

// Baseline: every sample's neighbourhood checked, no segment walk, no skip.
void BM_NaiveSafetySweepForest(benchmark::State& state) {
  const auto& map = forest_map();
  const Trajectory tr = trajectory_ahead();
  const ExecutorParams p;
  for (auto _ : state) {
    double t_out = std::numeric_limits<double>::infinity();
    for (const auto& smp : tr)
      if (!map.is_free_around(smp.p_W, p.safety_radius)) {
        t_out = smp.t;
        break;
      }
    benchmark::DoNotOptimize(t_out);
  }
}
BENCHMARK(BM_NaiveSafetySweepForest)->Unit(benchmark::kMicrosecond);

std::vector<Eigen::Vector3d> targets_around(const Eigen::Vector3d& c) {
  std::vector<Eigen::Vector3d> t;
  for (int k = 0; k < 16; ++k) {
    const double a = 2.0 * kPi * k / 16.0;
    t.push_back(c + Eigen::Vector3d(2.8 * std::cos(a), 2.8 * std::sin(a), 0.2 * std::sin(3 * a)));
  }
  return t;
}

void BM_VisibilityCheckForest(benchmark::State& state) {
  const auto& map = forest_map();
  const Eigen::Vector3d cam = drone_at_50().p_W;
  const auto targets = targets_around(cam);
  const ExecutorParams p;
  std::size_t k = 0, visible = 0;
  for (auto _ : state) {
    const auto r = check_visibility(cam, targets[k++ % targets.size()], map, p);
    visible += r.ok();
    benchmark::DoNotOptimize(r);
  }
  state.counters["visible_fraction"] = double(visible) / double(state.iterations());
}
BENCHMARK(BM_VisibilityCheckForest);

// Baseline: OctoMap's castRay (stops at the first occupied voxel, unknown ignored).
void BM_CastRayVisibilityForest(benchmark::State& state) {
  const auto& tree = forest_map().octree();
  const Eigen::Vector3d cam = drone_at_50().p_W;
  const auto targets = targets_around(cam);
  std::size_t k = 0;
  for (auto _ : state) {
    const Eigen::Vector3d d = targets[k++ % targets.size()] - cam;
    octomap::point3d end;
    const bool hit = tree.castRay(octomap::point3d(cam.x(), cam.y(), cam.z()),
                                  octomap::point3d(d.x(), d.y(), d.z()), end, true, d.norm() - 0.3);
    benchmark::DoNotOptimize(hit);
  }
}
BENCHMARK(BM_CastRayVisibilityForest);

}  // namespace
