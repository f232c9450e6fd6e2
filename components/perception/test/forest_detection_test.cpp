// Image pipeline against ground truth in random forest scenes with ground and
// three other drones at 0.8-4 m: every detection must be a real drone (within
// 0.3 m), 90% within 5 cm + 2% of the range, and 90% of the drones the fast
// mode calls visible must be found. Built twice: a short default run and a long one labelled "stress".
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "swarmsight/perception/geometric_detections.hpp"
#include "test_scenes.hpp"

#ifndef SWARMSIGHT_FOREST_SCENES
#define SWARMSIGHT_FOREST_SCENES 25
#define SWARMSIGHT_FOREST_SUITE ImagePipelineInAForest
#else
#define SWARMSIGHT_FOREST_SUITE ImagePipelineInManyForests  // distinct ctest names per label
#endif

namespace swarmsight::perception {
namespace {

using namespace swarmsight::perception::testing;

TEST(SWARMSIGHT_FOREST_SUITE, FindsVisibleDronesAccuratelyWithoutFalseDetections) {
  const int scenes = SWARMSIGHT_FOREST_SCENES;
  std::mt19937_64 place(2024);
  std::uniform_real_distribution<double> ux(0.8, 4.0), uy(-2.5, 2.5), uz(-0.4, 0.4), yaw(-M_PI, M_PI);
  CameraRenderer renderer = make_renderer(17);
  DroneDetector detector = make_detector();
  std::mt19937_64 fast_rng(1);
  ForestSpec spec;
  spec.x_min = -3.0;
  spec.x_max = 9.0;
  spec.y_min = -6.0;
  spec.y_max = 6.0;
  spec.n_trees = 18;
  spec.clearance = 0.5;
  int detections = 0, false_detections = 0, inaccurate = 0, visible = 0, found_visible = 0;
  for (int i = 0; i < scenes; ++i) {
    std::vector<Eigen::Vector3d> targets;
    for (int k = 0; k < 3; ++k) targets.emplace_back(ux(place), uy(place), uz(place));
    Scene s = scene_with_targets(targets, /*ground=*/true);
    for (auto& d : s.drones) d.R_WD = Eigen::AngleAxisd(yaw(place), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    std::vector<Eigen::Vector3d> clear = {kObserverW};
    for (const auto& t : targets) clear.push_back(kObserverW + t);
    s.trees = random_forest(spec, 500 + i, clear);
    const RenderedFrame f = renderer.render(s, 0, kObserverW, kLevel);
    const FrameResult r = detector.process(f.depth_m, f.gray, renderer.intrinsics());
    std::vector<bool> matched(targets.size(), false);
    for (const Detection& d : r.detections) {
      ++detections;
      int best = -1;
      double best_err = 1e9;
      for (size_t k = 0; k < targets.size(); ++k) {
        const double e = (d.p_BT_B - targets[k]).norm();
        if (e < best_err) best_err = e, best = static_cast<int>(k);
      }
      if (best_err > 0.3) {
        ++false_detections;
        continue;
      }
      matched[best] = true;
      if (best_err > 0.05 + 0.02 * targets[best].norm()) ++inaccurate;
    }
    std::vector<int> ids;
    geometric_detections(s, 0, kObserverW, kLevel, CameraIntrinsics{}, CameraMount{}, GeometricDetectionParams{},
                         fast_rng, &ids);
    for (int id : ids) {
      ++visible;
      found_visible += matched[id - 1] ? 1 : 0;
    }
  }
  std::printf("%d scenes: %d detections, %d false, %d inaccurate; %d of %d geometrically visible found\n", scenes,
              detections, false_detections, inaccurate, found_visible, visible);
  EXPECT_EQ(false_detections, 0);
  // Beyond 3 m the bound is below 2 sigma of the depth noise, and partly hidden
  // drones shift their box: a few detections may exceed it, none grossly.
  EXPECT_LE(inaccurate, detections / 10);
  ASSERT_GT(visible, scenes);  // the scenes are not trivially empty
  EXPECT_GE(found_visible, 0.9 * visible);
}

}  // namespace
}  // namespace swarmsight::perception
