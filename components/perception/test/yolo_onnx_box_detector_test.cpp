#include "swarmsight/perception/yolo_onnx_box_detector.hpp"

#include <cstdio>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "swarmsight/perception/drone_detector.hpp"
#include "tiny_onnx.hpp"

namespace swarmsight::perception {
namespace {

using namespace swarmsight::perception::testing;
using ::testing::HasSubstr;

std::string temp_path(const std::string& name) {
  return std::string(SWARMSIGHT_BINARY_DIR) + "/yolo_test_" + name;
}

std::string expect_construction_error(const YoloDetectorParams& p) {
  try {
    YoloOnnxBoxDetector sut(p);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception";
  return "";
}

// A 32x32-input model whose 16 anchors all say: box centred (12, 8), 8 x 4 px, score 0.9.
YoloDetectorParams tiny_model_params(const std::string& name, std::vector<int64_t> out_shape = {1, 5, 16}) {
  YoloDetectorParams p;
  p.model_path = temp_path(name);
  write_file(p.model_path, tiny_yolo_model(32, 32, 8, {12.0f, 8.0f, 8.0f, 4.0f, 0.9f}, out_shape));
  p.input_width = 32;
  p.input_height = 32;
  return p;
}

TEST(YoloOnnxBoxDetector, RejectsAnEmptyModelPath) {
  EXPECT_THAT(expect_construction_error(YoloDetectorParams{}), HasSubstr("no model_path configured"));
}

TEST(YoloOnnxBoxDetector, RejectsAMissingFileNamingThePath) {
  YoloDetectorParams p;
  p.model_path = "/nonexistent/drone.onnx";
  const std::string e = expect_construction_error(p);
  EXPECT_THAT(e, HasSubstr("'/nonexistent/drone.onnx'"));
  EXPECT_THAT(e, HasSubstr("file not found"));
}

TEST(YoloOnnxBoxDetector, RejectsAFileThatIsNotOnnx) {
  YoloDetectorParams p;
  p.model_path = temp_path("garbage.onnx");
  write_file(p.model_path, "this is not a protobuf");
  const std::string e = expect_construction_error(p);
  EXPECT_THAT(e, HasSubstr(p.model_path));
  EXPECT_THAT(e, HasSubstr("cannot be loaded as ONNX"));
}

TEST(YoloOnnxBoxDetector, RejectsAnInputSizeTheModelDoesNotAccept) {
  YoloDetectorParams p = tiny_model_params("tiny_size.onnx");
  p.input_width = 64;  // the model's reshape only fits 32 x 32
  const std::string e = expect_construction_error(p);
  EXPECT_THAT(e, HasSubstr("does not accept input [1, 2, 32, 64]"));
}

TEST(YoloOnnxBoxDetector, RejectsAnOutputThatIsNotAYoloHead) {
  const std::string e = expect_construction_error(tiny_model_params("tiny_flat.onnx", {1, 80}));
  EXPECT_THAT(e, HasSubstr("output [1, 80] is not a YOLOv8 head"));
}

TEST(YoloOnnxBoxDetector, LoadsAValidModelAndCountsItsClasses) {
  YoloOnnxBoxDetector sut(tiny_model_params("tiny_ok.onnx"));
  EXPECT_EQ(sut.classes(), 1);
}

TEST(YoloOnnxBoxDetector, DecodesBoxesBackToImagePixelsAfterNms) {
  YoloOnnxBoxDetector sut(tiny_model_params("tiny_decode.onnx"));
  // 64 x 48 image into a 32 x 32 input: scale 0.5, 4 px padding top and bottom.
  const cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(2.0f));
  const cv::Mat gray(48, 64, CV_8UC1, cv::Scalar(100));
  const auto boxes = sut.detect(depth, gray, CameraIntrinsics{64, 48, 40.0, 40.0, 32.0, 24.0});
  ASSERT_EQ(boxes.size(), 1u);  // 16 identical anchors, one after NMS
  // Input box x in [8, 16], y in [6, 10] -> image x in [16, 32], y in [4, 12].
  EXPECT_EQ(boxes[0].box.x, 16);
  EXPECT_EQ(boxes[0].box.y, 4);
  EXPECT_EQ(boxes[0].box.width, 16);
  EXPECT_EQ(boxes[0].box.height, 8);
  EXPECT_NEAR(boxes[0].score, 0.9, 1e-6);
}

TEST(YoloOnnxBoxDetector, DropsBoxesBelowTheScoreThreshold) {
  YoloDetectorParams p = tiny_model_params("tiny_thresh.onnx");
  p.score_threshold = 0.95;
  YoloOnnxBoxDetector sut(p);
  const cv::Mat depth(32, 32, CV_32FC1, cv::Scalar(2.0f)), gray(32, 32, CV_8UC1, cv::Scalar(0));
  EXPECT_TRUE(sut.detect(depth, gray, CameraIntrinsics{32, 32, 20.0, 20.0, 16.0, 16.0}).empty());
}

TEST(YoloOnnxBoxDetector, FeedsTheDepthRuleInThePipeline) {
  DroneDetector sut(DroneDetectorParams{}, CameraMount{},
                    std::make_unique<YoloOnnxBoxDetector>(tiny_model_params("tiny_pipeline.onnx")));
  const cv::Mat depth(48, 64, CV_32FC1, cv::Scalar(2.0f)), gray(48, 64, CV_8UC1, cv::Scalar(0));
  const FrameResult r = sut.process(depth, gray, CameraIntrinsics{64, 48, 40.0, 40.0, 32.0, 24.0});
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_GT(r.detections[0].p_CT_C.z(), 2.0);  // surface at 2 m plus the centre offset
}

}  // namespace
}  // namespace swarmsight::perception
