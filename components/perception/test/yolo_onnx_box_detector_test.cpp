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

// At a 32x32 input a YOLOv8 head has 16 + 4 + 1 = 21 anchors (strides 8, 16, 32).
constexpr int kAnchors32 = 21;

// A 32x32-input model in the layout of an Ultralytics YOLOv8 export,
// [1, rows, 21], whose anchor a outputs column a of `rows` (rows[r][a]): a
// 32x32 stride-32 convolution with zero weights gives one value per output
// channel (its bias), reshaped row-major to out_shape.
YoloDetectorParams export_layout_params(const std::string& name, const std::vector<std::vector<float>>& rows,
                                        std::vector<int64_t> out_shape = {}) {
  const int64_t n_rows = static_cast<int64_t>(rows.size());
  std::vector<float> head;
  for (const auto& r : rows) head.insert(head.end(), r.begin(), r.end());
  if (out_shape.empty()) out_shape = {1, n_rows, kAnchors32};
  YoloDetectorParams p;
  p.model_path = temp_path(name);
  write_file(p.model_path, tiny_yolo_model(32, 32, 32, head, out_shape));
  p.input_width = 32;
  p.input_height = 32;
  return p;
}

// Every anchor says: box centred (12, 8), 8 x 4 px, score 0.9.
YoloDetectorParams tiny_model_params(const std::string& name, std::vector<int64_t> out_shape = {}) {
  const std::vector<float> col = {12.0f, 8.0f, 8.0f, 4.0f, 0.9f};
  std::vector<std::vector<float>> rows;
  for (float v : col) rows.push_back(std::vector<float>(kAnchors32, v));
  return export_layout_params(name, rows, std::move(out_shape));
}

// Rows for anchors that are all background (score 0, a 1 px box) except `set`.
struct AnchorOut {
  int anchor;
  float cx, cy, w, h;
  std::vector<float> scores;
};
std::vector<std::vector<float>> rows_with(const std::vector<AnchorOut>& set, int classes = 1) {
  std::vector<std::vector<float>> rows(static_cast<size_t>(4 + classes), std::vector<float>(kAnchors32, 0.0f));
  for (int a = 0; a < kAnchors32; ++a) rows[2][a] = rows[3][a] = 1.0f;
  for (const AnchorOut& o : set) {
    rows[0][o.anchor] = o.cx;
    rows[1][o.anchor] = o.cy;
    rows[2][o.anchor] = o.w;
    rows[3][o.anchor] = o.h;
    for (size_t c = 0; c < o.scores.size(); ++c) rows[4 + c][o.anchor] = o.scores[c];
  }
  return rows;
}

// A 32 x 32 frame (input = image: no letterbox).
cv::Mat depth32() { return cv::Mat(32, 32, CV_32FC1, cv::Scalar(2.0f)); }
cv::Mat gray32() { return cv::Mat(32, 32, CV_8UC1, cv::Scalar(0)); }
CameraIntrinsics intrinsics32() { return {32, 32, 20.0, 20.0, 16.0, 16.0}; }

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
  const std::string e = expect_construction_error(tiny_model_params("tiny_flat.onnx", {1, 105}));
  EXPECT_THAT(e, HasSubstr("output [1, 105] is not a YOLOv8 head"));
  EXPECT_THAT(e, HasSubstr("2 dimensions instead of 3"));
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
  ASSERT_EQ(boxes.size(), 1u);  // 21 identical anchors, one after NMS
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

// --- The layout of a real Ultralytics YOLOv8 export ------------------------
// (ultralytics/nn/modules/head.py Detect._inference; engine/exporter.py
// export_onnx; docs/perception.md "Learned detector").

TEST(YoloV8Layout, AnchorCountsAreThoseOfTheStride8To32Grids) {
  EXPECT_EQ(yolov8_anchor_count(640, 640), 8400);  // the (1, 84, 8400) of Ultralytics' exporter comment
  EXPECT_EQ(yolov8_anchor_count(640, 480), 6300);
  EXPECT_EQ(yolov8_anchor_count(320, 256), 1680);  // the shipped model
  EXPECT_EQ(yolov8_anchor_count(32, 32), kAnchors32);
  EXPECT_EQ(yolov8_anchor_count(640, 640, 8, 64), 8500);  // YOLOv8-p6 at 640: + 10 x 10
}

TEST(YoloV8Layout, AcceptsOneAndTwoClassHeads) {
  EXPECT_EQ(YoloOnnxBoxDetector(export_layout_params("layout_nc1.onnx", rows_with({}, 1))).classes(), 1);
  EXPECT_EQ(YoloOnnxBoxDetector(export_layout_params("layout_nc2.onnx", rows_with({}, 2))).classes(), 2);
}

TEST(YoloV8Layout, RefusesAnchorsOnTheWrongAxisNamingIt) {
  // The same 105 values as [1, 21, 5]: anchors first (a transposed or YOLOv5-style export).
  const std::string e =
      expect_construction_error(export_layout_params("layout_transposed.onnx", rows_with({}), {1, kAnchors32, 5}));
  EXPECT_THAT(e, HasSubstr("output [1, 21, 5]"));
  EXPECT_THAT(e, HasSubstr("anchors are on axis 1"));
}

TEST(YoloV8Layout, RefusesAnAnchorCountThatIsNotAYoloV8Grid) {
  // 105 values as [1, 7, 15]: 15 anchors is no YOLOv8 grid at 32 x 32.
  const std::string e =
      expect_construction_error(export_layout_params("layout_anchors.onnx", rows_with({}), {1, 7, 15}));
  EXPECT_THAT(e, HasSubstr("15 anchors on axis 2, expected 21 anchors at 32x32"));
}

TEST(YoloV8Layout, RefusesClassScoresThatAreNotSigmoids) {
  auto rows = rows_with({{3, 10.0f, 10.0f, 4.0f, 4.0f, {2.5f}}});  // a raw logit
  const std::string e = expect_construction_error(export_layout_params("layout_logits.onnx", rows));
  EXPECT_THAT(e, HasSubstr("class score 2.5"));
  EXPECT_THAT(e, HasSubstr("outside [0, 1]"));
}

TEST(YoloV8Layout, RefusesNegativeBoxSizes) {
  // x1, y1, x2, y2 with x2 < x1 reads as a negative width in (cx, cy, w, h).
  auto rows = rows_with({{5, 10.0f, 10.0f, -4.0f, 4.0f, {0.5f}}});
  const std::string e = expect_construction_error(export_layout_params("layout_negative.onnx", rows));
  EXPECT_THAT(e, HasSubstr("(w, h) is negative at anchor 5"));
}

TEST(YoloV8Decoder, ReadsCentreAndSizeInInputPixels) {
  // Anchor 7: centre (20.5, 9), 6 x 3 px; input = image (32 x 32, no letterbox).
  YoloOnnxBoxDetector sut(export_layout_params("decode_box.onnx", rows_with({{7, 20.5f, 9.0f, 6.0f, 3.0f, {0.8f}}})));
  const auto boxes = sut.detect(depth32(), gray32(), intrinsics32());
  ASSERT_EQ(boxes.size(), 1u);
  // x in [17.5, 23.5) -> pixels 17..23, y in [7.5, 10.5) -> 7..10.
  EXPECT_EQ(boxes[0].box.x, 17);
  EXPECT_EQ(boxes[0].box.width, 7);
  EXPECT_EQ(boxes[0].box.y, 7);
  EXPECT_EQ(boxes[0].box.height, 4);
  EXPECT_NEAR(boxes[0].score, 0.8, 1e-6);
}

TEST(YoloV8Decoder, KeepsScoresAtOrAboveTheThresholdOnly) {
  YoloDetectorParams p =
      export_layout_params("decode_threshold.onnx",
                           rows_with({{1, 5.0f, 5.0f, 4.0f, 4.0f, {0.49f}}, {9, 20.0f, 20.0f, 4.0f, 4.0f, {0.51f}}}));
  p.score_threshold = 0.5;
  YoloOnnxBoxDetector sut(p);
  const auto boxes = sut.detect(depth32(), gray32(), intrinsics32());
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].box.x, 18);
  EXPECT_NEAR(boxes[0].score, 0.51, 1e-6);
}

TEST(YoloV8Decoder, NmsKeepsTheBestOfOverlappingBoxesAndAllSeparateOnes) {
  // Anchors 2 and 3 overlap (IoU 0.8): the 0.7 one goes; anchor 12 is apart.
  YoloOnnxBoxDetector sut(export_layout_params("decode_nms.onnx", rows_with({{2, 10.0f, 10.0f, 10.0f, 10.0f, {0.9f}},
                                                                             {3, 10.5f, 10.0f, 10.0f, 10.0f, {0.7f}},
                                                                             {12, 26.0f, 26.0f, 6.0f, 6.0f, {0.6f}}})));
  const auto boxes = sut.detect(depth32(), gray32(), intrinsics32());
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_NEAR(boxes[0].score, 0.9, 1e-6);
  EXPECT_EQ(boxes[0].box.x, 5);
  EXPECT_NEAR(boxes[1].score, 0.6, 1e-6);
  EXPECT_EQ(boxes[1].box.x, 23);
}

TEST(YoloV8Decoder, ScoresTheConfiguredClassOrTheBestOne) {
  const auto rows =
      rows_with({{4, 8.0f, 8.0f, 4.0f, 4.0f, {0.9f, 0.1f}}, {15, 24.0f, 24.0f, 4.0f, 4.0f, {0.2f, 0.8f}}}, 2);
  YoloDetectorParams p = export_layout_params("decode_class.onnx", rows);
  p.class_id = 1;
  const auto only1 = YoloOnnxBoxDetector(p).detect(depth32(), gray32(), intrinsics32());
  ASSERT_EQ(only1.size(), 1u);
  EXPECT_EQ(only1[0].box.x, 22);
  p.class_id = -1;
  EXPECT_EQ(YoloOnnxBoxDetector(p).detect(depth32(), gray32(), intrinsics32()).size(), 2u);
}

}  // namespace
}  // namespace swarmsight::perception
