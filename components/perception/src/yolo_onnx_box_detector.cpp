#include "swarmsight/perception/yolo_onnx_box_detector.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>

namespace swarmsight::perception {
namespace {

std::string shape_text(const cv::Mat& m) {
  std::ostringstream s;
  s << "[";
  for (int i = 0; i < m.dims; ++i) s << (i ? ", " : "") << m.size[i];
  s << "]";
  return s.str();
}

std::string first_line(const std::string& s) {
  // cv::Exception messages span several lines; keep the informative one.
  std::istringstream in(s);
  std::string line, best;
  while (std::getline(in, line))
    if (!line.empty() && (best.empty() || line.find("error:") != std::string::npos)) best = line;
  return best.empty() ? s : best;
}

}  // namespace

int yolov8_anchor_count(int input_width, int input_height, int min_stride, int max_stride) {
  int n = 0;
  for (int s = min_stride; s <= max_stride; s *= 2) n += ((input_height + s - 1) / s) * ((input_width + s - 1) / s);
  return n;
}

std::string check_yolov8_layout(const cv::Mat& out, int input_width, int input_height) {
  // Ultralytics YOLOv8 (ultralytics/nn/modules/head.py, Detect._inference):
  // output0 = cat(dbox, cls.sigmoid()) of shape [batch, 4 + nc, anchors], one
  // anchor per cell of the stride 8, 16 and 32 grids (P3-P5; the -p2 / -p6
  // variants add stride 4 / 64), boxes (cx, cy, w, h) in input pixels.
  const std::string head = "output " + shape_text(out) + " is not a YOLOv8 head [1, 4 + classes, anchors]: ";
  if (out.dims != 3) return head + std::to_string(out.dims) + " dimensions instead of 3";
  if (out.size[0] != 1) return head + "batch " + std::to_string(out.size[0]) + " instead of 1";
  const int p3_p5 = yolov8_anchor_count(input_width, input_height, 8, 32);
  const int p2_p5 = yolov8_anchor_count(input_width, input_height, 4, 32);
  const int p3_p6 = yolov8_anchor_count(input_width, input_height, 8, 64);
  auto is_anchor_count = [&](int n) { return n == p3_p5 || n == p2_p5 || n == p3_p6; };
  const std::string expected = std::to_string(p3_p5) + " anchors at " + std::to_string(input_width) + "x" +
                               std::to_string(input_height) + " (strides 8, 16, 32; " + std::to_string(p2_p5) +
                               " with P2, " + std::to_string(p3_p6) + " with P6)";
  if (!is_anchor_count(out.size[2])) {
    if (is_anchor_count(out.size[1]) && out.size[2] >= 5)
      return head + "anchors are on axis 1 ([1, anchors, " + std::to_string(out.size[2]) +
             "], transposed or a YOLOv5-style export); YOLOv8 puts them last";
    return head + std::to_string(out.size[2]) + " anchors on axis 2, expected " + expected;
  }
  if (out.size[1] < 5) return head + std::to_string(out.size[1]) + " rows, need 4 box rows and at least one class";
  // On the start-up probe (all-zero input) a real export still has its
  // layout: w, h >= 0 (DFL distances are non-negative) and scores in [0, 1].
  const int n = out.size[2];
  const float* o = out.ptr<float>();
  for (int i = 0; i < n; ++i) {
    if (!(o[2 * n + i] >= 0.0f && o[3 * n + i] >= 0.0f))
      return head + "row 2 or 3 (w, h) is negative at anchor " + std::to_string(i) +
             ": rows 0-3 are not (cx, cy, w, h)";
    for (int c = 4; c < out.size[1]; ++c) {
      const float v = o[c * n + i];
      if (!(v >= 0.0f && v <= 1.0f))
        return head + "class score " + std::to_string(v) + " (row " + std::to_string(c) + ", anchor " +
               std::to_string(i) + ") outside [0, 1]: not sigmoid scores (raw logits, or an objectness layout)";
    }
  }
  return "";
}

YoloOnnxBoxDetector::YoloOnnxBoxDetector(const YoloDetectorParams& p) : p_(p) {
  const std::string who = "YoloOnnxBoxDetector: model '" + p.model_path + "': ";
  if (p.model_path.empty()) throw std::runtime_error("YoloOnnxBoxDetector: no model_path configured");
  if (!std::ifstream(p.model_path).good()) throw std::runtime_error(who + "file not found or not readable");
  try {
    net_ = cv::dnn::readNetFromONNX(p.model_path);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(who + "cannot be loaded as ONNX: " + first_line(e.what()));
  }
  if (net_.empty()) throw std::runtime_error(who + "loaded an empty network");
  net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);

  // A trial run with the configured input size: wrong sizes fail here, at
  // start-up, not on the first frame.
  const int dims[] = {1, 2, p.input_height, p.input_width};
  cv::Mat zeros(4, dims, CV_32F, cv::Scalar(0));
  cv::Mat out;
  // OpenCV logs its own multi-line ERROR before throwing; our exception says
  // it in one line, so silence the library while probing.
  const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  try {
    net_.setInput(zeros);
    out = net_.forward();
    cv::utils::logging::setLogLevel(level);
  } catch (const cv::Exception& e) {
    cv::utils::logging::setLogLevel(level);
    throw std::runtime_error(who + "does not accept input [1, 2, " + std::to_string(p.input_height) + ", " +
                             std::to_string(p.input_width) + "]: " + first_line(e.what()));
  }
  const std::string layout = check_yolov8_layout(out, p.input_width, p.input_height);
  if (!layout.empty()) throw std::runtime_error(who + layout);
  classes_ = out.size[1] - 4;
  if (p.class_id >= classes_)
    throw std::runtime_error(who + "class_id " + std::to_string(p.class_id) + " but the model has " +
                             std::to_string(classes_) + " classes");
}

YoloOnnxBoxDetector::Letterbox YoloOnnxBoxDetector::make_blob(const cv::Mat& depth_m, const cv::Mat& gray) {
  Letterbox lb;
  const int W = depth_m.cols, H = depth_m.rows;
  lb.scale = std::min(double(p_.input_width) / W, double(p_.input_height) / H);
  const int w = std::max(1, static_cast<int>(std::lround(W * lb.scale)));
  const int h = std::max(1, static_cast<int>(std::lround(H * lb.scale)));
  lb.pad_x = (p_.input_width - w) / 2;
  lb.pad_y = (p_.input_height - h) / 2;
  const int dims[] = {1, 2, p_.input_height, p_.input_width};
  blob_.create(4, dims, CV_32F);
  cv::Mat ch_d(p_.input_height, p_.input_width, CV_32F, blob_.ptr<float>(0, 0));
  cv::Mat ch_g(p_.input_height, p_.input_width, CV_32F, blob_.ptr<float>(0, 1));
  ch_d.setTo(0.0f);
  ch_g.setTo(114.0f / 255.0f);
  cv::Mat d_norm;
  cv::min(depth_m * (1.0 / p_.depth_norm), 1.0, d_norm);
  cv::patchNaNs(d_norm, 0.0);
  cv::max(d_norm, 0.0, d_norm);
  gray.convertTo(plane_g_, CV_32F, 1.0 / 255.0);
  const cv::Rect roi(lb.pad_x, lb.pad_y, w, h);
  // Nearest for depth (no mixing across discontinuities), linear for gray.
  cv::resize(d_norm, ch_d(roi), roi.size(), 0, 0, cv::INTER_NEAREST);
  cv::resize(plane_g_, ch_g(roi), roi.size(), 0, 0, cv::INTER_LINEAR);
  return lb;
}

std::vector<BoxCandidate> YoloOnnxBoxDetector::detect(const cv::Mat& depth_m, const cv::Mat& gray,
                                                      const CameraIntrinsics& /*K*/) {
  const Letterbox lb = make_blob(depth_m, gray);
  net_.setInput(blob_);
  const cv::Mat out = net_.forward();
  if (out.dims != 3 || out.size[1] != classes_ + 4)
    throw std::runtime_error("unexpected output shape " + shape_text(out));
  const int n = out.size[2];
  const float* o = out.ptr<float>();
  std::vector<cv::Rect> rects;
  std::vector<float> scores;
  for (int i = 0; i < n; ++i) {
    float score = 0.0f;
    if (p_.class_id >= 0) {
      score = o[(4 + p_.class_id) * n + i];
    } else {
      for (int c = 0; c < classes_; ++c) score = std::max(score, o[(4 + c) * n + i]);
    }
    if (!(score >= p_.score_threshold)) continue;
    const double cx = o[i], cy = o[n + i], w = o[2 * n + i], h = o[3 * n + i];
    const double x0 = (cx - 0.5 * w - lb.pad_x) / lb.scale, y0 = (cy - 0.5 * h - lb.pad_y) / lb.scale;
    const double x1 = (cx + 0.5 * w - lb.pad_x) / lb.scale, y1 = (cy + 0.5 * h - lb.pad_y) / lb.scale;
    if (!(std::isfinite(x0) && std::isfinite(y0) && std::isfinite(x1) && std::isfinite(y1))) continue;
    const int ix0 = static_cast<int>(std::floor(x0)), iy0 = static_cast<int>(std::floor(y0));
    rects.emplace_back(ix0, iy0, std::max(1, static_cast<int>(std::ceil(x1)) - ix0),
                       std::max(1, static_cast<int>(std::ceil(y1)) - iy0));
    scores.push_back(score);
  }
  std::vector<int> keep;
  cv::dnn::NMSBoxes(rects, scores, static_cast<float>(p_.score_threshold), static_cast<float>(p_.nms_threshold),
                    keep);
  std::vector<BoxCandidate> boxes;
  for (int k : keep) {
    BoxCandidate c;
    c.box = {rects[k].x, rects[k].y, rects[k].width, rects[k].height};
    c.score = scores[k];
    boxes.push_back(std::move(c));
  }
  return boxes;
}

}  // namespace swarmsight::perception
