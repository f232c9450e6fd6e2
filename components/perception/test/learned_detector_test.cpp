// The shipped learned model (models/drone_yolo.onnx, models/drone_yolo.md)
// through the production path: DroneDetectorConfig `backend: yolo` ->
// YoloOnnxBoxDetector (cv::dnn) -> the depth rule, on rendered frames
// committed under test/data/learned_detector (seed 77 of `swarmsight
// perception dataset`, a seed the model was not trained on).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "swarmsight/perception/detector_dataset.hpp"
#include "swarmsight/perception/detector_evaluation.hpp"
#include "swarmsight/perception/drone_detector_config.hpp"

namespace swarmsight::perception {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path data_dir() { return fs::path(SWARMSIGHT_SOURCE_DIR) / "components/perception/test/data/learned_detector"; }

std::map<std::string, std::vector<DatasetBox>> load_truth() {
  std::map<std::string, std::vector<DatasetBox>> out;
  std::ifstream in(data_dir() / "truth.csv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line))
    if (!line.empty()) {
      const TruthRow r = parse_truth_csv_line(line);
      out[r.stem].push_back(r.box);
    }
  return out;
}

TEST(ShippedYoloModel, BackendYoloRunsTheShippedModelAtItsInputSize) {
  DroneDetectorConfig c;
  c.backend = "yolo";
  const YoloDetectorParams p = yolo_params_for(c);
  EXPECT_EQ(p.model_path, shipped_yolo_model_path());
  EXPECT_EQ(p.input_width, kShippedYoloInputWidth);
  EXPECT_EQ(p.input_height, kShippedYoloInputHeight);
  const auto backend = make_box_detector(c);  // loads and checks the layout: throws if anything is off
  EXPECT_EQ(backend->name(), "yolo_onnx");
  EXPECT_EQ(dynamic_cast<const YoloOnnxBoxDetector&>(*backend).classes(), 1);
}

TEST(ShippedYoloModel, ABackendYoloModelFileThatIsMissingIsAClearStartUpError) {
  DroneDetectorConfig c;
  c.backend = "yolo";
  c.yolo.model_path = "/nonexistent/models/drone_yolo.onnx";
  try {
    make_box_detector(c);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'/nonexistent/models/drone_yolo.onnx'"));
    EXPECT_THAT(e.what(), HasSubstr("file not found"));
  }
}

TEST(ShippedYoloModel, FindsTheRenderedDronesWithin3mAccuratelyAfterTheDepthRule) {
  const auto truth = load_truth();
  ASSERT_FALSE(truth.empty()) << "no test data under " << data_dir();
  DroneDetectorConfig c;
  c.backend = "yolo";
  const DatasetParams dp;
  DroneDetector detector = make_drone_detector(c, dp.camera.camera.mount());
  const CameraIntrinsics intr = dp.camera.camera.intrinsics();
  // Targets: drones within 3 m with at least half of their in-image
  // silhouette visible (the fast mode's definition of visible,
  // GeometricDetectionParams::min_visible_fraction). Found = a detection
  // within 0.3 m whose range is within 5 cm + 3% of the true range.
  DetectorEvaluation targets, everything;
  int frames = 0;
  for (const auto& e : fs::directory_iterator(data_dir() / "images")) {
    const std::string stem = e.path().stem().string();
    const cv::Mat gray = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
    const cv::Mat depth = cv::imread((data_dir() / "depth" / (stem + ".png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(gray.empty() || depth.empty()) << stem;
    const FrameResult r = detector.process(depth, gray, intr);
    ASSERT_TRUE(r.ok()) << r.message;
    std::vector<DatasetBox> want;
    const auto it = truth.find(stem);
    const std::vector<DatasetBox> all = it == truth.end() ? std::vector<DatasetBox>{} : it->second;
    for (const DatasetBox& b : all)
      if (b.range() <= 3.0 && 2 * b.visible_px >= b.unoccluded_px) want.push_back(b);
    targets.add_frame(want, r.detections, 0.0);
    everything.add_frame(all, r.detections, 0.0);
    ++frames;
  }
  const EvaluationBin& t = targets.bin(DetectorEvaluation::kAll);
  const EvaluationBin& a = everything.bin(DetectorEvaluation::kAll);
  std::printf(
      "%d frames: %d targets within 3 m, %d found, %d of them within 5 cm + 3%%; all %d drones: recall %.3f, "
      "precision %.3f\n",
      frames, t.truths, t.found, t.within_target, a.truths, a.recall(), a.precision());
  ASSERT_GE(t.truths, 20);
  EXPECT_GE(double(t.within_target) / t.truths, 0.9);
}

}  // namespace
}  // namespace swarmsight::perception
