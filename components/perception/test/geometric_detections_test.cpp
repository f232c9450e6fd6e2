#include "swarmsight/perception/geometric_detections.hpp"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_scenes.hpp"  // from components/perception/test

namespace swarmsight::perception {
namespace {

using namespace swarmsight::perception::testing;

std::vector<Detection> detect(const Scene& s, std::mt19937_64& rng, GeometricDetectionParams p = {},
                              std::vector<int>* ids = nullptr) {
  return geometric_detections(s, 0, kObserverW, kLevel, CameraIntrinsics{}, CameraMount{}, p, rng, ids);
}

TEST(GeometricDetections, DetectsADroneAheadInRange) {
  std::mt19937_64 rng(1);
  const auto sut = detect(scene_with_targets({{2.0, 0.3, 0.1}}), rng);
  ASSERT_EQ(sut.size(), 1u);
  EXPECT_LT((sut[0].p_BT_B - Eigen::Vector3d(2.0, 0.3, 0.1)).norm(), 0.05);
  EXPECT_EQ(sut[0].target_id, kAnonymousTarget);
}

TEST(GeometricDetections, ExpressesTheDetectionInTheRotatedObserverBody) {
  const Eigen::Matrix3d R_WB = (Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  const Eigen::Vector3d p_BT_B(2.0, 0.2, -0.1);
  Scene s = scene_with_targets({});
  s.drones.push_back(drone(1, kObserverW + R_WB * p_BT_B));
  std::mt19937_64 rng(1);
  const auto sut =
      geometric_detections(s, 0, kObserverW, R_WB, CameraIntrinsics{}, CameraMount{}, GeometricDetectionParams{}, rng);
  ASSERT_EQ(sut.size(), 1u);
  EXPECT_LT((sut[0].p_BT_B - p_BT_B).norm(), 0.05);
}

TEST(GeometricDetections, IgnoresADroneBeyondMaxDepth) {
  std::mt19937_64 rng(1);
  EXPECT_TRUE(detect(scene_with_targets({{4.8, 0.0, 0.0}}), rng).empty());
}

TEST(GeometricDetections, IgnoresADroneOutsideTheFieldOfView) {
  std::mt19937_64 rng(1);
  // 45 deg to the left: outside the 40 deg half field of view.
  EXPECT_TRUE(detect(scene_with_targets({{2.0, 2.0, 0.0}}), rng).empty());
  EXPECT_TRUE(detect(scene_with_targets({{-2.0, 0.0, 0.0}}), rng).empty());
}

TEST(GeometricDetections, IgnoresADroneWhoseSilhouetteIsCutByTheImageBorder) {
  std::mt19937_64 rng(1);
  // Centre just inside the image (u ~ 633 px), silhouette not.
  EXPECT_TRUE(detect(scene_with_targets({body_point_at_pixel(633, 243, 2.0)}), rng).empty());
}

TEST(GeometricDetections, IgnoresADroneBehindATree) {
  Scene s = scene_with_targets({{3.0, 0.0, 0.0}});
  s.trees.push_back({1.5, 0.0, 0.2, 0.0, 8.0});
  std::mt19937_64 rng(1);
  EXPECT_TRUE(detect(s, rng).empty());
}

TEST(GeometricDetections, IgnoresADroneHiddenBehindAnotherDrone) {
  std::mt19937_64 rng(1);
  std::vector<int> ids;
  const auto sut = detect(scene_with_targets({{1.0, 0.0, 0.02}, {3.0, 0.0, 0.02}}), rng, {}, &ids);
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_EQ(ids[0], 1);
}

TEST(GeometricDetections, DetectsADroneWhenLessThanHalfIsHidden) {
  Scene s = scene_with_targets({{2.5, 0.0, 0.02}});
  s.trees.push_back({1.2, 0.15 * 1.2 / 2.5 + 0.02, 0.06, 0.0, 8.0});
  std::mt19937_64 rng(1);
  EXPECT_EQ(detect(s, rng).size(), 1u);
}

TEST(GeometricDetections, ReturnsNothingForANaNObserverPose) {
  std::mt19937_64 rng(1);
  const auto sut = geometric_detections(scene_with_targets({{2.0, 0.0, 0.0}}), 0, Eigen::Vector3d(0.0, std::nan(""), 1.5),
                                        kLevel, CameraIntrinsics{}, CameraMount{}, GeometricDetectionParams{}, rng);
  EXPECT_TRUE(sut.empty());
}

TEST(GeometricDetections, ReportsTrueIdsWhenConfigured) {
  GeometricDetectionParams p;
  p.report_ids = true;
  std::mt19937_64 rng(1);
  const auto sut = detect(scene_with_targets({{2.0, 0.5, 0.0}, {3.0, -0.5, 0.0}}), rng, p);
  ASSERT_EQ(sut.size(), 2u);
  EXPECT_EQ(sut[0].target_id, 1);
  EXPECT_EQ(sut[1].target_id, 2);
}

TEST(GeometricDetections, ReportsTheNoiseModelCovariance) {
  std::mt19937_64 rng(1);
  const auto sut = detect(scene_with_targets({{3.0, 0.0, 0.0}}), rng);
  ASSERT_EQ(sut.size(), 1u);
  const CameraMount m;
  const Eigen::Matrix3d expected =
      m.R_BC * DetectionNoiseModel{}.covariance_C(sut[0].p_CT_C, CameraIntrinsics{}) * m.R_BC.transpose();
  EXPECT_LT((sut[0].cov_B - expected).norm(), 1e-12);
}

TEST(GeometricDetections, SameSeedGivesTheSameDetections) {
  std::mt19937_64 a(5), b(5);
  const Scene s = scene_with_targets({{2.0, 0.3, 0.1}});
  EXPECT_EQ(detect(s, a)[0].p_BT_B, detect(s, b)[0].p_BT_B);
}

TEST(AttachTrueIds, GivesImageDetectionsTheIdOfTheDroneInTheirBox) {
  CameraRenderer renderer = make_renderer();
  const Scene s = scene_with_targets({{1.8, 0.5, 0.0}, {3.2, -0.6, 0.2}});
  const RenderedFrame f = renderer.render(s, 0, kObserverW, kLevel);
  DroneDetector det = make_detector();
  std::vector<Detection> sut = det.process(f.depth_m, f.gray, renderer.intrinsics()).detections;
  ASSERT_EQ(sut.size(), 2u);
  attach_true_ids(sut, f.drone_id);
  for (const auto& d : sut) EXPECT_EQ(d.target_id, d.p_BT_B.y() > 0 ? 1 : 2);
}

// --- Both modes describe the same sensor --------------------------------------

struct ErrorStats {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d std = Eigen::Vector3d::Zero();
  int n = 0;
};

ErrorStats stats(const std::vector<Eigen::Vector3d>& e) {
  ErrorStats s;
  s.n = static_cast<int>(e.size());
  for (const auto& x : e) s.mean += x;
  s.mean /= std::max(1, s.n);
  for (const auto& x : e) s.std += (x - s.mean).cwiseAbs2();
  s.std = (s.std / std::max(1, s.n - 1)).cwiseSqrt();
  return s;
}

// Errors per body axis of N seeded targets at one range (random bearing
// within +-0.18 rad, yaw and frame noise), image pipeline against fast mode
// (whose noise model is scaled by noise_scale). Returns the disagreements.
std::vector<std::string> compare_modes(double range, double noise_scale) {
  const int n = 120;
  std::mt19937_64 placement(static_cast<uint64_t>(range * 1000));
  std::mt19937_64 fast_rng(99);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), yaw(-M_PI, M_PI);
  CameraRenderer renderer = make_renderer(static_cast<int>(range * 10));
  DroneDetector detector = make_detector();
  GeometricDetectionParams fast;
  fast.noise.sigma_ray_0 *= noise_scale;
  fast.noise.sigma_ray_k *= noise_scale;
  fast.noise.sigma_lateral_0 *= noise_scale;
  fast.noise.sigma_u_px *= noise_scale;
  fast.noise.sigma_v_px *= noise_scale;
  std::vector<Eigen::Vector3d> e_image, e_fast;
  std::vector<std::string> failures;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_BT_B(range, jitter(placement) * range * 0.6, jitter(placement) * range * 0.3);
    Scene s = scene_with_targets({p_BT_B});
    s.drones[1].R_WD = Eigen::AngleAxisd(yaw(placement), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const RenderedFrame f = renderer.render(s, 0, kObserverW, kLevel);
    const FrameResult r = detector.process(f.depth_m, f.gray, renderer.intrinsics());
    const auto g = detect(s, fast_rng, fast);
    if (r.detections.size() != 1 || g.size() != 1) {
      failures.push_back("sample " + std::to_string(i) + ": image " + std::to_string(r.detections.size()) +
                         " detections, fast " + std::to_string(g.size()));
      continue;
    }
    e_image.push_back(r.detections[0].p_BT_B - p_BT_B);
    e_fast.push_back(g[0].p_BT_B - p_BT_B);
  }
  const ErrorStats a = stats(e_image), b = stats(e_fast);
  std::printf("range %.1f m: image mean %+.4f %+.4f %+.4f std %.4f %.4f %.4f | fast mean %+.4f %+.4f %+.4f std %.4f %.4f %.4f\n",
              range, a.mean.x(), a.mean.y(), a.mean.z(), a.std.x(), a.std.y(), a.std.z(), b.mean.x(), b.mean.y(),
              b.mean.z(), b.std.x(), b.std.y(), b.std.z());
  for (int k = 0; k < 3; ++k) {
    const double se = std::sqrt((a.std[k] * a.std[k] + b.std[k] * b.std[k]) / n);
    // Means within 3 standard errors + 3 mm; stds within 30% (about 4
    // standard errors at n = 120) or 1.5 mm.
    if (std::fabs(a.mean[k] - b.mean[k]) > 3.0 * se + 0.003)
      failures.push_back("axis " + std::to_string(k) + " mean " + std::to_string(a.mean[k]) + " vs " +
                         std::to_string(b.mean[k]));
    if (std::fabs(a.std[k] - b.std[k]) > std::max(0.3 * a.std[k], 0.0015))
      failures.push_back("axis " + std::to_string(k) + " std " + std::to_string(a.std[k]) + " vs " +
                         std::to_string(b.std[k]));
  }
  return failures;
}

class ModesAgree : public ::testing::TestWithParam<double> {};

TEST_P(ModesAgree, OnDetectionNoiseMeanAndStdPerAxis) {
  const auto failures = compare_modes(GetParam(), 1.0);
  EXPECT_TRUE(failures.empty()) << ::testing::PrintToString(failures);
}

// The comparison has teeth: a fast mode with twice the noise is caught.
TEST(ModesAgree, ComparisonRejectsAFastModeWithDoubleNoise) {
  EXPECT_FALSE(compare_modes(2.0, 2.0).empty());
}

INSTANTIATE_TEST_SUITE_P(Ranges, ModesAgree, ::testing::Values(1.0, 2.0, 3.0));

TEST(ModesAgree, OnWhichDronesAreVisibleInAForest) {
  // Random targets around an observer in a forest: the image pipeline and the
  // fast mode should take the same detect / no-detect decision.
  ForestSpec spec;
  spec.x_min = -2.0;
  spec.x_max = 8.0;
  spec.y_min = -5.0;
  spec.y_max = 5.0;
  spec.n_trees = 14;
  spec.clearance = 0.6;
  std::mt19937_64 placement(3);
  std::uniform_real_distribution<double> ux(0.8, 4.2), uy(-2.5, 2.5), uz(-0.4, 0.4);
  CameraRenderer renderer = make_renderer(3);
  DroneDetector detector = make_detector();
  std::mt19937_64 fast_rng(1);
  int agree = 0, visible = 0;
  const int n = 80;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_BT_B(ux(placement), uy(placement), uz(placement));
    Scene s = scene_with_targets({p_BT_B}, /*ground=*/true);
    s.trees = random_forest(spec, 100 + i, {kObserverW, kObserverW + p_BT_B});
    const RenderedFrame f = renderer.render(s, 0, kObserverW, kLevel);
    const bool by_image = !detector.process(f.depth_m, f.gray, renderer.intrinsics()).detections.empty();
    const bool by_geometry = !detect(s, fast_rng).empty();
    agree += by_image == by_geometry ? 1 : 0;
    visible += by_geometry ? 1 : 0;
  }
  EXPECT_GT(visible, n / 4);  // the scenes are not trivially empty
  std::printf("visibility: %d of %d decisions agree, %d visible by geometry\n", agree, n, visible);
  EXPECT_GE(agree, 0.9 * n);
}

}  // namespace
}  // namespace swarmsight::perception
