#include "swarmsight/perception/drone_detector.hpp"

#include <cmath>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "swarmsight/perception/classical_box_detector.hpp"
#include "swarmsight/perception/drone_detector_config.hpp"
#include "test_scenes.hpp"

namespace swarmsight::perception {
namespace {

using namespace swarmsight::perception::testing;
using ::testing::HasSubstr;

double tolerance(double range) { return 0.05 + 0.02 * range; }

// --- Accuracy on rendered images -------------------------------------------

struct PlacementCase {
  const char* name;
  double u, v, z;  // where the centre projects and its camera depth
};

class DetectsRenderedDrone : public ::testing::TestWithParam<PlacementCase> {};

TEST_P(DetectsRenderedDrone, WithinFiveCentimetresPlusTwoPercentOfRange) {
  const PlacementCase c = GetParam();
  const Eigen::Vector3d p_BT_B = body_point_at_pixel(c.u, c.v, c.z);
  CameraRenderer renderer = make_renderer();
  DroneDetector sut = make_detector();
  for (int frame = 0; frame < 5; ++frame) {
    const RenderedFrame f = renderer.render(scene_with_targets({p_BT_B}), 0, kObserverW, kLevel);
    const FrameResult r = sut.process(f.depth_m, f.gray, renderer.intrinsics());
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_EQ(r.detections.size(), 1u) << "frame " << frame;
    EXPECT_LT((r.detections[0].p_BT_B - p_BT_B).norm(), tolerance(p_BT_B.norm())) << "frame " << frame;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Placements, DetectsRenderedDrone,
    ::testing::Values(PlacementCase{"Centre1m", 321, 243, 1.0}, PlacementCase{"Centre2m", 321, 243, 2.0},
                      PlacementCase{"Centre3m", 321, 243, 3.0}, PlacementCase{"RightEdge1m", 560, 243, 1.0},
                      PlacementCase{"RightEdge2m", 600, 243, 2.0}, PlacementCase{"LeftEdge3m", 30, 200, 3.0},
                      PlacementCase{"TopEdge2m", 200, 40, 2.0}, PlacementCase{"BottomCorner3m", 610, 465, 3.0}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(DroneDetector, LocatesADronePartlyHiddenBehindATree) {
  // Target 2.5 m ahead; a thin trunk at 1.2 m covers roughly its left third.
  const Eigen::Vector3d p_BT_B(2.5, 0.0, 0.02);
  Scene s = scene_with_targets({p_BT_B});
  const double y_edge = 0.15 * 1.2 / 2.5;  // the target's left rim seen at 1.2 m
  s.trees.push_back({1.2, y_edge + 0.02, 0.06, 0.0, 8.0});
  CameraRenderer renderer = make_renderer();
  const RenderedFrame f = renderer.render(s, 0, kObserverW, kLevel);
  const RenderedFrame unoccluded = renderer.render(scene_with_targets({p_BT_B}), 0, kObserverW, kLevel);
  const double hidden = 1.0 - double(cv::countNonZero(f.drone_id == 1)) / cv::countNonZero(unoccluded.drone_id == 1);
  ASSERT_GT(hidden, 0.2);
  ASSERT_LT(hidden, 0.5);
  DroneDetector sut = make_detector();
  const FrameResult r = sut.process(f.depth_m, f.gray, renderer.intrinsics());
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_LT((r.detections[0].p_BT_B - p_BT_B).norm(), tolerance(2.5));
}

TEST(DroneDetector, LocatesADroneFromARolledAndPitchedObserver) {
  const Eigen::Matrix3d R_WB = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(0.12, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  const Eigen::Vector3d p_BT_B(2.2, -0.3, 0.25);
  Scene s = scene_with_targets({});
  s.drones.push_back(drone(1, kObserverW + R_WB * p_BT_B));
  CameraRenderer renderer = make_renderer();
  const RenderedFrame f = renderer.render(s, 0, kObserverW, R_WB);
  DroneDetector sut = make_detector();
  const FrameResult r = sut.process(f.depth_m, f.gray, renderer.intrinsics());
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_LT((r.detections[0].p_BT_B - p_BT_B).norm(), tolerance(p_BT_B.norm()));
}

TEST(DroneDetector, FindsNothingWhenTheDroneIsFullyBehindATree) {
  Scene s = scene_with_targets({{3.0, 0.0, 0.02}});
  s.trees.push_back({1.5, 0.0, 0.2, 0.0, 8.0});
  CameraRenderer renderer = make_renderer();
  const RenderedFrame f = renderer.render(s, 0, kObserverW, kLevel);
  ASSERT_EQ(cv::countNonZero(f.drone_id == 1), 0);
  DroneDetector sut = make_detector();
  const FrameResult r = sut.process(f.depth_m, f.gray, renderer.intrinsics());
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.detections.empty());
}

TEST(DroneDetector, FindsTwoDronesInOneImage) {
  const Eigen::Vector3d a(1.8, 0.5, 0.0), b(3.2, -0.6, 0.2);
  CameraRenderer renderer = make_renderer();
  const RenderedFrame f = renderer.render(scene_with_targets({a, b}), 0, kObserverW, kLevel);
  DroneDetector sut = make_detector();
  const FrameResult r = sut.process(f.depth_m, f.gray, renderer.intrinsics());
  ASSERT_EQ(r.detections.size(), 2u);
  for (const Eigen::Vector3d& truth : {a, b}) {
    double best = 1e9;
    for (const auto& d : r.detections) best = std::min(best, (d.p_BT_B - truth).norm());
    EXPECT_LT(best, tolerance(truth.norm()));
  }
}

TEST(DroneDetector, FindsADroneInFrontOfATrunkAndTheGround) {
  const Eigen::Vector3d p_BT_B(2.0, 0.0, -0.3);
  Scene s = scene_with_targets({p_BT_B}, /*ground=*/true);
  s.trees.push_back({3.0, 0.05, 0.25, 0.0, 8.0});
  CameraRenderer renderer = make_renderer();
  const RenderedFrame f = renderer.render(s, 0, kObserverW, kLevel);
  DroneDetector sut = make_detector();
  const FrameResult r = sut.process(f.depth_m, f.gray, renderer.intrinsics());
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_LT((r.detections[0].p_BT_B - p_BT_B).norm(), tolerance(2.0));
}

TEST(DroneDetector, FindsNothingInAForestWithoutDrones) {
  Scene s;
  s.ground = true;
  ForestSpec spec;
  spec.x_min = -10.0;
  spec.x_max = 30.0;
  spec.n_trees = 60;
  s.trees = random_forest(spec, 11, {kObserverW});
  CameraRenderer renderer = make_renderer();
  DroneDetector sut = make_detector();
  int false_positives = 0;
  for (int k = 0; k < 16; ++k) {
    const double yaw = k * 2.0 * M_PI / 16.0;
    const Eigen::Matrix3d R_WB = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const RenderedFrame f = renderer.render(s, 0, kObserverW, R_WB);
    false_positives += static_cast<int>(sut.process(f.depth_m, f.gray, renderer.intrinsics()).detections.size());
  }
  EXPECT_EQ(false_positives, 0);
}

TEST(DroneDetector, AcceptsMillimetreDepthLikeMetreDepth) {
  const Eigen::Vector3d p_BT_B(2.0, 0.2, 0.0);
  CameraRenderer renderer = make_renderer();
  const RenderedFrame f = renderer.render(scene_with_targets({p_BT_B}), 0, kObserverW, kLevel);
  DroneDetector sut = make_detector();
  const FrameResult r_m = sut.process(f.depth_m, f.gray, renderer.intrinsics());
  const FrameResult r_mm = sut.process(depth_to_mm(f.depth_m), f.gray, renderer.intrinsics());
  ASSERT_EQ(r_m.detections.size(), 1u);
  ASSERT_EQ(r_mm.detections.size(), 1u);
  EXPECT_LT((r_m.detections[0].p_BT_B - r_mm.detections[0].p_BT_B).norm(), 0.002);
}

TEST(DroneDetector, NeverWritesIntoTheCallersDepthBufferWhenTheEncodingChanges) {
  // The component wraps DDS message bytes without copying; a 32FC1 frame
  // followed by a 16UC1 frame of the same size must not reuse the first
  // frame's (by then freed) memory as the conversion buffer.
  CameraRenderer renderer = make_renderer();
  DroneDetector sut = make_detector();
  const RenderedFrame f = renderer.render(scene_with_targets({{2.0, 0.0, 0.0}}), 0, kObserverW, kLevel);
  std::vector<float> external(f.depth_m.begin<float>(), f.depth_m.end<float>());
  const std::vector<float> before = external;
  const cv::Mat wrapped(f.depth_m.rows, f.depth_m.cols, CV_32FC1, external.data());
  ASSERT_EQ(sut.process(wrapped, f.gray, renderer.intrinsics()).detections.size(), 1u);
  ASSERT_EQ(sut.process(depth_to_mm(f.depth_m), f.gray, renderer.intrinsics()).detections.size(), 1u);
  EXPECT_TRUE(external == before) << "the 16UC1 conversion wrote into the earlier frame's buffer";
}

TEST(DroneDetector, ReportsCovarianceOfTheNoiseModelRotatedIntoTheBody) {
  CameraRenderer renderer = make_renderer();
  const RenderedFrame f = renderer.render(scene_with_targets({{3.0, 0.0, 0.0}}), 0, kObserverW, kLevel);
  DroneDetector sut = make_detector();
  const FrameResult r = sut.process(f.depth_m, f.gray, renderer.intrinsics());
  ASSERT_EQ(r.detections.size(), 1u);
  const Detection& d = r.detections[0];
  const Eigen::Matrix3d expected = CameraMount{}.R_BC * DetectionNoiseModel{}.covariance_C(d.p_CT_C, CameraIntrinsics{}) *
                                   CameraMount{}.R_BC.transpose();
  EXPECT_LT((d.cov_B - expected).norm(), 1e-12);
  // Ahead of the drone the ray is body x: its variance dominates.
  EXPECT_GT(d.cov_B(0, 0), 10.0 * d.cov_B(1, 1));
}

// --- Bad input: counted, never thrown ---------------------------------------

class BadInput : public ::testing::Test {
 protected:
  CameraIntrinsics K;
  cv::Mat depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(0.0f));
  cv::Mat gray = cv::Mat(480, 640, CV_8UC1, cv::Scalar(0));
  DroneDetector sut = make_detector();
};

TEST_F(BadInput, EmptyDepthIsCountedAsEmptyImage) {
  const FrameResult r = sut.process(cv::Mat(), gray, K);
  EXPECT_EQ(r.status, FrameStatus::kEmptyImage);
  EXPECT_THAT(r.message, HasSubstr("depth image is empty"));
  EXPECT_EQ(sut.counters().frame(FrameStatus::kEmptyImage), 1u);
}

TEST_F(BadInput, EmptyGrayIsCountedAsEmptyImage) {
  EXPECT_EQ(sut.process(depth, cv::Mat(), K).status, FrameStatus::kEmptyImage);
  EXPECT_EQ(sut.counters().frame(FrameStatus::kEmptyImage), 1u);
}

TEST_F(BadInput, DepthSizeDifferentFromCameraInfoIsCountedAsSizeMismatch) {
  K.width = 320;
  const FrameResult r = sut.process(depth, gray, K);
  EXPECT_EQ(r.status, FrameStatus::kSizeMismatch);
  EXPECT_THAT(r.message, HasSubstr("depth 640x480, gray 640x480, camera_info 320x480"));
  EXPECT_EQ(sut.counters().frame(FrameStatus::kSizeMismatch), 1u);
}

TEST_F(BadInput, GraySizeDifferentFromDepthIsCountedAsSizeMismatch) {
  EXPECT_EQ(sut.process(depth, cv::Mat(240, 320, CV_8UC1), K).status, FrameStatus::kSizeMismatch);
}

TEST_F(BadInput, UnsupportedDepthEncodingIsCounted) {
  EXPECT_EQ(sut.process(cv::Mat(480, 640, CV_8UC1), gray, K).status, FrameStatus::kUnsupportedEncoding);
  EXPECT_EQ(sut.counters().frame(FrameStatus::kUnsupportedEncoding), 1u);
}

TEST_F(BadInput, NonFiniteIntrinsicsAreCounted) {
  K.fx = std::nan("");
  EXPECT_EQ(sut.process(depth, gray, K).status, FrameStatus::kBadIntrinsics);
  EXPECT_EQ(sut.counters().frame(FrameStatus::kBadIntrinsics), 1u);
}

TEST_F(BadInput, NaNDepthPixelsAreIgnored) {
  CameraRenderer renderer = make_renderer();
  RenderedFrame f = renderer.render(scene_with_targets({{2.0, 0.0, 0.0}}), 0, kObserverW, kLevel);
  f.depth_m(cv::Rect(0, 0, 100, 100)).setTo(std::nan(""));
  const FrameResult r = sut.process(f.depth_m, f.gray, K);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.detections.size(), 1u);
}

// A backend returning fixed boxes, or throwing.
class FakeBackend : public BoxDetector {
 public:
  explicit FakeBackend(std::vector<BoxCandidate> boxes, bool throws = false) : boxes_(std::move(boxes)), throws_(throws) {}
  std::vector<BoxCandidate> detect(const cv::Mat&, const cv::Mat&, const CameraIntrinsics&) override {
    if (throws_) throw std::runtime_error("model exploded");
    return boxes_;
  }
  std::string name() const override { return "fake"; }

 private:
  std::vector<BoxCandidate> boxes_;
  bool throws_;
};

TEST_F(BadInput, BoxWithoutValidDepthIsRejectedAndCounted) {
  BoxCandidate c;
  c.box = {100, 100, 30, 10};
  DroneDetector fake(DroneDetectorParams{}, CameraMount{}, std::make_unique<FakeBackend>(std::vector{c}));
  const FrameResult r = fake.process(depth, gray, K);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.detections.empty());
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].reason, BoxRejection::kNoValidDepth);
  EXPECT_EQ(fake.counters().rejected(BoxRejection::kNoValidDepth), 1u);
}

TEST_F(BadInput, BoxOutsideTheImageIsRejectedAndCounted) {
  BoxCandidate c;
  c.box = {700, 100, 30, 10};
  DroneDetector fake(DroneDetectorParams{}, CameraMount{}, std::make_unique<FakeBackend>(std::vector{c}));
  fake.process(depth, gray, K);
  EXPECT_EQ(fake.counters().rejected(BoxRejection::kBoxOutsideImage), 1u);
}

TEST_F(BadInput, BackendExceptionIsCountedWithItsMessage) {
  DroneDetector fake(DroneDetectorParams{}, CameraMount{}, std::make_unique<FakeBackend>(std::vector<BoxCandidate>{}, true));
  const FrameResult r = fake.process(depth, gray, K);
  EXPECT_EQ(r.status, FrameStatus::kBackendError);
  EXPECT_THAT(r.message, HasSubstr("fake: model exploded"));
  EXPECT_EQ(fake.counters().frame(FrameStatus::kBackendError), 1u);
}

TEST(IntrinsicsFromCameraInfo, ReadsFocalLengthsAndPrincipalPointFromK) {
  const CameraIntrinsics sut = intrinsics_from_camera_info(640, 480, {387.0, 0.0, 321.0, 0.0, 388.0, 243.0, 0.0, 0.0, 1.0});
  EXPECT_EQ(sut.width, 640);
  EXPECT_EQ(sut.height, 480);
  EXPECT_DOUBLE_EQ(sut.fx, 387.0);
  EXPECT_DOUBLE_EQ(sut.fy, 388.0);
  EXPECT_DOUBLE_EQ(sut.cx, 321.0);
  EXPECT_DOUBLE_EQ(sut.cy, 243.0);
}

// --- Parameters ---------------------------------------------------------------

TEST(DroneDetectorParams, RejectsUnknownKeyNamingIt) {
  const YAML::Node n = YAML::Load("{quantile: 0.25, qantile: 0.3}");
  try {
    params::load<DroneDetectorParams>(n, "drone_detector");
    FAIL() << "expected ParamError";
  } catch (const params::ParamError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown parameter 'qantile'"));
  }
}

TEST(DroneDetectorParams, RejectsMaxDepthBelowMinDepth) {
  const YAML::Node n = YAML::Load("{min_depth: 2.0, max_depth: 1.0}");
  EXPECT_THROW(
      {
        try {
          params::load<DroneDetectorParams>(n, "drone_detector");
        } catch (const params::ParamError& e) {
          EXPECT_THAT(e.what(), HasSubstr("'max_depth' = 1"));
          throw;
        }
      },
      params::ParamError);
}

TEST(DroneDetectorConfig, LoadsAllPartsFromOneFlatMap) {
  const auto sut = params::load<DroneDetectorConfig>(
      YAML::Load("{quantile: 0.3, noise_sigma_ray_k: 0.002, classical_max_metric_height: 0.5, yolo_input_width: 320}"),
      "drone_detector");
  EXPECT_DOUBLE_EQ(sut.detector.depth_rule.quantile, 0.3);
  EXPECT_DOUBLE_EQ(sut.detector.noise.sigma_ray_k, 0.002);
  EXPECT_DOUBLE_EQ(sut.classical.max_metric_height, 0.5);
  EXPECT_EQ(sut.yolo.input_width, 320);
}

TEST(DroneDetectorConfig, RejectsAnUnknownBackend) {
  try {
    params::load<DroneDetectorConfig>(YAML::Load("{backend: magic}"), "drone_detector");
    FAIL() << "expected ParamError";
  } catch (const params::ParamError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'backend' = magic violates rule: one of {classical, yolo, yolo_onnx}"));
  }
}

TEST(DroneDetectorConfig, RequiresAModelPathForTheYoloBackend) {
  try {
    params::load<DroneDetectorConfig>(YAML::Load("{backend: yolo_onnx}"), "drone_detector");
    FAIL() << "expected ParamError";
  } catch (const params::ParamError& e) {
    EXPECT_THAT(e.what(), HasSubstr("yolo_model_path"));
  }
}

TEST(MakeDroneDetector, BuildsTheClassicalBackendByDefault) {
  const DroneDetector sut = make_drone_detector(DroneDetectorConfig{}, CameraMount{});
  EXPECT_EQ(sut.backend().name(), "classical");
}

TEST(MakeDroneDetector, FailsAtStartUpForAMissingYoloModel) {
  DroneDetectorConfig c;
  c.backend = "yolo_onnx";
  c.yolo.model_path = "/nonexistent/m.onnx";
  EXPECT_THROW(make_drone_detector(c, CameraMount{}), std::runtime_error);
}

}  // namespace
}  // namespace swarmsight::perception
