#pragma once
// YOLOv8 box backend through cv::dnn (paper, Sec. V: YOLOv8 on a 2-channel
// depth + gray image). Input: one NCHW float blob [1, 2, H, W] with channel 0
// = depth / depth_norm (clipped to [0, 1], 0 = invalid) and channel 1 = gray /
// 255, letterboxed (aspect kept, centred, padding 0 / 114/255). Output: the
// YOLOv8 head [1, 4 + classes, anchors] with rows (cx, cy, w, h) in input
// pixels followed by class scores; boxes above score_threshold go through NMS.
//
// Construction fails fast with std::runtime_error naming the model path and
// the reason: no path, missing file, unreadable model, input size the model
// does not accept, or an output that is not a YOLOv8 head (check_yolov8_layout
// names what differs). The layout followed is Ultralytics' Detect head and
// ONNX export, cited in docs/perception.md ("Learned detector").
#include <string>
#include <vector>

#include <opencv2/dnn.hpp>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/box_detector.hpp"

namespace swarmsight::perception {

struct YoloDetectorParams {
  std::string model_path;
  int input_width = 640;   ///< [px] network input, multiple of 32 for YOLOv8
  int input_height = 480;  ///< [px]
  double depth_norm = 5.0;       ///< [m] depth that maps to 1.0
  double score_threshold = 0.5;  ///< [1]
  double nms_threshold = 0.45;   ///< [1] IoU
  int class_id = 0;              ///< drone class index; -1 = best class, any

  template <class V>
  void visit(V& v) {
    v("yolo_model_path", model_path, "", "YOLOv8 ONNX model (2-channel depth + gray input)");
    v("yolo_input_width", input_width, "px", "network input width", params::range(8, 4096));
    v("yolo_input_height", input_height, "px", "network input height", params::range(8, 4096));
    v("yolo_depth_norm", depth_norm, "m", "depth mapped to 1.0 in the input", params::positive());
    v("yolo_score_threshold", score_threshold, "1", "minimum class score", params::range(0.0, 1.0));
    v("yolo_nms_threshold", nms_threshold, "1", "IoU threshold of non-maximum suppression", params::range(0.0, 1.0));
    v("yolo_class_id", class_id, "1", "class index of drones (-1: any class)", params::range(-1, 10000));
  }
};

/// Anchors of a YOLOv8 head at this input size: one per cell of each grid
/// from min_stride to max_stride (doubling), cells rounded up.
int yolov8_anchor_count(int input_width, int input_height, int min_stride = 8, int max_stride = 32);

/// Empty when `out` (the model's output for an all-zero input) has the layout
/// of an Ultralytics YOLOv8 detection export, else what differs: dimensions,
/// batch, anchor count (or anchors on the wrong axis), negative w / h, class
/// scores outside [0, 1].
std::string check_yolov8_layout(const cv::Mat& out, int input_width, int input_height);

class YoloOnnxBoxDetector final : public BoxDetector {
 public:
  /// Throws std::runtime_error (path + reason) when the model cannot be used.
  explicit YoloOnnxBoxDetector(const YoloDetectorParams& p);
  std::vector<BoxCandidate> detect(const cv::Mat& depth_m, const cv::Mat& gray, const CameraIntrinsics& K) override;
  std::string name() const override { return "yolo_onnx"; }
  int classes() const { return classes_; }

 private:
  struct Letterbox {
    double scale = 1.0;
    int pad_x = 0, pad_y = 0;
  };
  Letterbox make_blob(const cv::Mat& depth_m, const cv::Mat& gray);

  YoloDetectorParams p_;
  cv::dnn::Net net_;
  int classes_ = 0;
  cv::Mat blob_, plane_d_, plane_g_;
};

}  // namespace swarmsight::perception
