// The rendered detector data set: boxes from the drone-id mask with the
// occluded / edge-cut flags, the YOLO label format, the truth side file and
// determinism per seed (the library and the `swarmsight perception dataset`
// command itself).
#include "swarmsight/perception/detector_dataset.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "swarmsight/perception/detector_evaluation.hpp"

namespace swarmsight::perception {
namespace {

namespace fs = std::filesystem;

cv::Mat mask_with(int rows, int cols, const std::vector<std::pair<cv::Rect, int>>& fills) {
  cv::Mat m(rows, cols, CV_32SC1, cv::Scalar(kNoDrone));
  for (const auto& [r, id] : fills) m(r).setTo(id);
  return m;
}

TEST(DatasetBoxes, ComeFromTheMaskWithOcclusionAndEdgeFlagsAndSkipHiddenDrones) {
  // Drone 1: 10x10 alone, half hidden in the scene. Drone 2: cut by the left
  // border. Drone 3: hidden completely. Drone 4: only 3 pixels visible.
  const cv::Mat scene =
      mask_with(40, 60, {{cv::Rect(10, 10, 5, 10), 1}, {cv::Rect(0, 25, 6, 4), 2}, {cv::Rect(40, 30, 3, 1), 4}});
  const std::vector<cv::Mat> solo = {
      mask_with(40, 60, {{cv::Rect(10, 10, 10, 10), 1}}), mask_with(40, 60, {{cv::Rect(0, 25, 6, 4), 2}}),
      mask_with(40, 60, {{cv::Rect(30, 5, 8, 8), 3}}), mask_with(40, 60, {{cv::Rect(40, 30, 6, 6), 4}})};
  const auto boxes = boxes_from_mask(scene, solo, {1, 2, 3, 4}, DatasetParams{});
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0].drone_id, 1);
  EXPECT_EQ(boxes[0].box.x, 10);
  EXPECT_EQ(boxes[0].box.y, 10);
  EXPECT_EQ(boxes[0].box.width, 5);
  EXPECT_EQ(boxes[0].box.height, 10);
  EXPECT_EQ(boxes[0].visible_px, 50);
  EXPECT_EQ(boxes[0].unoccluded_px, 100);
  EXPECT_TRUE(boxes[0].occluded);
  EXPECT_FALSE(boxes[0].edge_cut);
  EXPECT_EQ(boxes[1].drone_id, 2);
  EXPECT_FALSE(boxes[1].occluded);
  EXPECT_TRUE(boxes[1].edge_cut);
}

TEST(DatasetLabels, AreYoloClassCentreSizeNormalisedToTheImage) {
  DatasetBox b;
  b.box = {10, 20, 30, 40};  // pixels [10, 40) x [20, 60) of a 100 x 200 image
  EXPECT_EQ(yolo_label_text({b, b}, 100, 200),
            "0 0.250000 0.200000 0.300000 0.200000\n"
            "0 0.250000 0.200000 0.300000 0.200000\n");
}

TEST(DatasetTruth, SideFileLinesRoundTrip) {
  DatasetBox b;
  b.drone_id = 3;
  b.box = {1, 2, 3, 4};
  b.visible_px = 7;
  b.unoccluded_px = 9;
  b.occluded = true;
  b.p_CT_C = {0.5, -0.25, 2.0};
  const TruthRow r = parse_truth_csv_line(truth_csv_line("000042", b));
  EXPECT_EQ(r.stem, "000042");
  EXPECT_EQ(r.box.drone_id, 3);
  EXPECT_EQ(r.box.box.height, 4);
  EXPECT_TRUE(r.box.occluded);
  EXPECT_FALSE(r.box.edge_cut);
  EXPECT_NEAR(r.box.range(), b.range(), 1e-6);
  EXPECT_THROW(parse_truth_csv_line("000042,x,1"), std::runtime_error);
}

TEST(DatasetFrames, AreTheSameForTheSameSeedAndDifferForAnother) {
  const DatasetParams p;
  const DatasetFrame a = make_dataset_frame(p, 5, 3), b = make_dataset_frame(p, 5, 3), c = make_dataset_frame(p, 5, 4);
  ASSERT_FALSE(a.boxes.empty());
  EXPECT_EQ(yolo_label_text(a.boxes, 640, 480), yolo_label_text(b.boxes, 640, 480));
  EXPECT_EQ(cv::norm(a.image.gray, b.image.gray, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.image.depth_m, b.image.depth_m, cv::NORM_INF), 0.0);
  EXPECT_NE(yolo_label_text(a.boxes, 640, 480), yolo_label_text(c.boxes, 640, 480));
  EXPECT_EQ(a.split, "train");
  EXPECT_EQ(dataset_split(p, 8), "val");
  EXPECT_EQ(dataset_split(p, 9), "test");
}

TEST(DatasetFrames, BoxTheDronesTheRendererPlacedWithTheirTrueRanges) {
  const DatasetParams p;
  int boxes = 0;
  for (int i = 0; i < 20; ++i) {
    const DatasetFrame f = make_dataset_frame(p, 11, i);
    for (const DatasetBox& b : f.boxes) {
      ++boxes;
      EXPECT_GE(b.visible_px, p.min_visible_px);
      EXPECT_LE(b.visible_px, b.unoccluded_px);
      EXPECT_GE(b.range(), p.min_range - 1e-9);
      EXPECT_LE(b.range(), p.max_range + 1e-9);
      // The box holds exactly the drone's pixels of the mask.
      const cv::Mat roi = f.image.drone_id(cv::Rect(b.box.x, b.box.y, b.box.width, b.box.height));
      EXPECT_EQ(cv::countNonZero(roi == b.drone_id), b.visible_px);
    }
  }
  EXPECT_GT(boxes, 20);
}

std::string read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string labels_of(const fs::path& dir) {
  std::string all;
  for (const char* split : {"train", "val", "test"}) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir / "labels" / split)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) all += f.filename().string() + ":" + read_all(f);
    all += read_all(dir / "truth" / (std::string(split) + ".csv"));
  }
  return all;
}

TEST(DatasetCommand, WritesTheSameLabelsByteForByteForTheSameSeed) {
  const fs::path root = fs::path(SWARMSIGHT_BINARY_DIR) / "dataset_command_test";
  fs::remove_all(root);
  const std::string exe = std::string(SWARMSIGHT_BINARY_DIR) + "/bin/swarmsight perception dataset --frames 12";
  auto run = [&](const std::string& dir, int seed) {
    const std::string cmd = exe + " --seed " + std::to_string(seed) + " --out " + (root / dir).string() + " > " +
                            (root.string() + "_" + dir + ".log") + " 2>&1";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(run("a", 3), 0);
  ASSERT_EQ(run("b", 3), 0);
  ASSERT_EQ(run("c", 4), 0);
  const std::string a = labels_of(root / "a"), b = labels_of(root / "b"), c = labels_of(root / "c");
  EXPECT_GT(a.size(), 500u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(read_all(root / "a" / "images" / "test" / "000009.png"),
            read_all(root / "b" / "images" / "test" / "000009.png"));
  EXPECT_EQ(read_all(root / "a" / "depth" / "val" / "000008.png"),
            read_all(root / "b" / "depth" / "val" / "000008.png"));
  fs::remove_all(root);
}

TEST(DetectorEvaluation, MatchesNearestWithinTheGateAndBinsByTrueRange) {
  DatasetBox near, far, hidden;
  near.p_CT_C = {0.0, 0.0, 0.9};
  far.p_CT_C = {0.5, 0.0, 2.5};
  far.occluded = true;
  hidden.p_CT_C = {-1.0, 0.0, 1.5};
  hidden.edge_cut = true;
  Detection d_near, d_far, d_false;
  d_near.p_CT_C = {0.0, 0.0, 0.92};  // 2 cm long
  d_far.p_CT_C = {0.5, 0.0, 2.7};    // 20 cm long: found, outside 5 cm + 3%
  d_false.p_CT_C = {2.0, 0.0, 3.5};  // nothing there
  DetectorEvaluation ev;
  ev.add_frame({near, far, hidden}, {d_far, d_false, d_near}, 0.01);
  EXPECT_EQ(ev.bin(DetectorEvaluation::kAll).truths, 3);
  EXPECT_EQ(ev.bin(DetectorEvaluation::kAll).found, 2);
  EXPECT_EQ(ev.bin(DetectorEvaluation::kAll).within_target, 1);
  EXPECT_NEAR(ev.bin(DetectorEvaluation::kAll).precision(), 2.0 / 3.0, 1e-12);
  EXPECT_EQ(ev.bin(DetectorEvaluation::kUpTo1m).found, 1);
  EXPECT_NEAR(ev.bin(DetectorEvaluation::kUpTo1m).mean_range_error(), 0.02, 1e-9);
  EXPECT_EQ(ev.bin(DetectorEvaluation::k2To3m).found, 1);
  EXPECT_EQ(ev.bin(DetectorEvaluation::kOccluded).found, 1);
  EXPECT_EQ(ev.bin(DetectorEvaluation::kEdgeCut).truths, 1);
  EXPECT_EQ(ev.bin(DetectorEvaluation::kEdgeCut).found, 0);
  EXPECT_EQ(ev.bin(DetectorEvaluation::kOver3m).false_positives, 1);
}

}  // namespace
}  // namespace swarmsight::perception
