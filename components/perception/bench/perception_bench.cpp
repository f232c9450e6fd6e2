// Perception benchmarks (issue 5): render depth + gray at 640x480 in a forest
// with 3 other drones in view, detect on it, and the fast geometric mode.
// Baselines in the same run: a naive renderer that traces every pixel against
// every object (no frustum culling, depth only), and render + detect per
// observer against the fast mode. CPU times are process CPU time, so work
// OpenCV spreads over its thread pool is counted.
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include <Eigen/Geometry>

#include "swarmsight/common/geometry.hpp"
#include "swarmsight/perception/camera_renderer.hpp"
#include "swarmsight/perception/classical_box_detector.hpp"
#include "swarmsight/perception/drone_detector.hpp"
#include "swarmsight/perception/geometric_detections.hpp"

namespace {

using namespace swarmsight::perception;

const Eigen::Vector3d kObserver(20.0, 0.0, 1.5);

// The paper's forest (~75 trees in 100 x 25 m) with drone 0 at kObserver and
// three drones ahead of it, 1.8 to 3.6 m away.
Scene forest_scene() {
  Scene s;
  std::vector<Eigen::Vector3d> drones = {kObserver, kObserver + Eigen::Vector3d(1.8, 0.6, 0.1),
                                         kObserver + Eigen::Vector3d(2.7, -0.9, -0.1),
                                         kObserver + Eigen::Vector3d(3.6, 0.4, 0.2)};
  s.trees = random_forest(ForestSpec{}, 5, drones);
  // Keep the three in view: no trunk between them and the observer.
  std::vector<TreeCylinder> kept;
  for (const auto& t : s.trees)
    if (!(t.x > kObserver.x() && t.x < kObserver.x() + 4.0 && std::fabs(t.y) < 1.4)) kept.push_back(t);
  s.trees = kept;
  for (int i = 0; i < 4; ++i) s.drones.push_back({i, drones[i], Eigen::Matrix3d::Identity(), {0.15, 0.15, 0.05}});
  return s;
}

void BM_RenderDepthGray640x480(benchmark::State& state) {
  const Scene s = forest_scene();
  CameraRenderer r(CameraSimParams{}, CameraMount{});
  RenderedFrame f;
  for (auto _ : state) {
    r.render(s, 0, kObserver, Eigen::Matrix3d::Identity(), f);
    benchmark::DoNotOptimize(f.depth_m.data);
  }
}
BENCHMARK(BM_RenderDepthGray640x480)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// Baseline: every pixel against every tree, drone and the ground, depth only.
void BM_BaselineNaiveRenderDepthOnly(benchmark::State& state) {
  const Scene s = forest_scene();
  const CameraIntrinsics K;
  const CameraMount m;
  cv::Mat depth(K.height, K.width, CV_32FC1);
  const Eigen::Matrix3d R_WC = m.R_BC;
  const Eigen::Vector3d p = kObserver + m.p_BC;
  for (auto _ : state) {
    for (int v = 0; v < K.height; ++v) {
      float* row = depth.ptr<float>(v);
      for (int u = 0; u < K.width; ++u) {
        const Eigen::Vector3d d = R_WC * K.ray_C(u, v);
        double best = std::numeric_limits<double>::infinity();
        if (d.z() < 0) best = (s.ground_z - p.z()) / d.z();
        for (const auto& t : s.trees) {
          const double ox = p.x() - t.x, oy = p.y() - t.y;
          const double A = d.x() * d.x() + d.y() * d.y(), B = d.x() * ox + d.y() * oy,
                       C = ox * ox + oy * oy - t.radius * t.radius;
          const auto root = swarmsight::geometry::first_root(A, B, C);
          if (!root) continue;
          const double z = *root;
          const double hz = p.z() + z * d.z();
          if (z > 0 && z < best && hz >= t.z_min && hz <= t.z_max) best = z;
        }
        for (const auto& dr : s.drones) {
          if (dr.id == 0) continue;
          const Eigen::Vector3d o = (p - dr.p_WD).cwiseQuotient(dr.semi_axes), dd = d.cwiseQuotient(dr.semi_axes);
          const double A = dd.squaredNorm(), B = o.dot(dd), C = o.squaredNorm() - 1.0;
          const auto root = swarmsight::geometry::first_root(A, B, C);
          if (!root) continue;
          const double z = *root;
          if (z > 0 && z < best) best = z;
        }
        row[u] = best <= 5.0 ? static_cast<float>(best) : 0.0f;
      }
    }
    benchmark::DoNotOptimize(depth.data);
  }
}
BENCHMARK(BM_BaselineNaiveRenderDepthOnly)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

void BM_DetectClassical640x480(benchmark::State& state) {
  const Scene s = forest_scene();
  CameraRenderer r(CameraSimParams{}, CameraMount{});
  const RenderedFrame f = r.render(s, 0, kObserver, Eigen::Matrix3d::Identity());
  DroneDetector det(DroneDetectorParams{}, CameraMount{}, std::make_unique<ClassicalBoxDetector>());
  size_t found = 0;
  for (auto _ : state) {
    const FrameResult res = det.process(f.depth_m, f.gray, r.intrinsics());
    found = res.detections.size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["detections"] = static_cast<double>(found);
}
BENCHMARK(BM_DetectClassical640x480)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// Per observer and frame: render + detect (image mode) ...
void BM_ImageModeRenderAndDetect(benchmark::State& state) {
  const Scene s = forest_scene();
  CameraRenderer r(CameraSimParams{}, CameraMount{});
  DroneDetector det(DroneDetectorParams{}, CameraMount{}, std::make_unique<ClassicalBoxDetector>());
  RenderedFrame f;
  double found = 0, frames = 0;
  for (auto _ : state) {
    r.render(s, 0, kObserver, Eigen::Matrix3d::Identity(), f);
    found += static_cast<double>(det.process(f.depth_m, f.gray, r.intrinsics()).detections.size());
    ++frames;
  }
  state.counters["detections_per_frame"] = found / frames;
}
BENCHMARK(BM_ImageModeRenderAndDetect)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// ... against the fast geometric mode, same scene.
void BM_FastModeSameScene(benchmark::State& state) {
  const Scene s = forest_scene();
  std::mt19937_64 rng(1);
  double found = 0, frames = 0;
  for (auto _ : state) {
    found += static_cast<double>(geometric_detections(s, 0, kObserver, Eigen::Matrix3d::Identity(), CameraIntrinsics{},
                                                      CameraMount{}, GeometricDetectionParams{}, rng)
                                     .size());
    ++frames;
  }
  state.counters["detections_per_frame"] = found / frames;
}
BENCHMARK(BM_FastModeSameScene)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();

// Fast mode for one observer in a 100-drone swarm spread over the forest.
void BM_FastModeOneObserverOf100(benchmark::State& state) {
  Scene s;
  std::mt19937_64 place(9);
  std::uniform_real_distribution<double> ux(0.0, 100.0), uy(-12.0, 12.0), uz(1.0, 2.0);
  std::vector<Eigen::Vector3d> pos;
  for (int i = 0; i < 100; ++i) pos.emplace_back(ux(place), uy(place), uz(place));
  s.trees = random_forest(ForestSpec{}, 5, pos);
  for (int i = 0; i < 100; ++i) s.drones.push_back({i, pos[i], Eigen::Matrix3d::Identity(), {0.15, 0.15, 0.05}});
  std::mt19937_64 rng(1);
  int observer = 0;
  for (auto _ : state) {
    auto d = geometric_detections(s, observer, pos[observer], Eigen::Matrix3d::Identity(), CameraIntrinsics{},
                                  CameraMount{}, GeometricDetectionParams{}, rng);
    benchmark::DoNotOptimize(d.data());
    observer = (observer + 1) % 100;
  }
}
BENCHMARK(BM_FastModeOneObserverOf100)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();

}  // namespace
