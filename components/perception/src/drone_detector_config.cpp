#include "swarmsight/perception/drone_detector_config.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace swarmsight::perception {

std::string shipped_yolo_model_path() {
  // The source tree's copy (a build), else the installed one: <prefix>/share/swarmsight/models
  // next to <prefix>/bin/swarmsight (a .deb in /usr, `cmake --install --prefix P`).
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(SWARMSIGHT_SHIPPED_YOLO_MODEL, ec)) return SWARMSIGHT_SHIPPED_YOLO_MODEL;
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    const fs::path installed = fs::path(std::string(exe, static_cast<std::size_t>(n))).parent_path().parent_path() /
                               "share" / "swarmsight" / "models" / "drone_yolo.onnx";
    if (fs::exists(installed, ec)) return installed.string();
  }
  return SWARMSIGHT_SHIPPED_YOLO_MODEL;  // missing: the backend's error names this path
}

YoloDetectorParams yolo_params_for(const DroneDetectorConfig& c) {
  YoloDetectorParams p = c.yolo;
  if (c.backend == "yolo" && p.model_path.empty()) {
    p.model_path = shipped_yolo_model_path();
    p.input_width = kShippedYoloInputWidth;
    p.input_height = kShippedYoloInputHeight;
  }
  return p;
}

std::unique_ptr<BoxDetector> make_box_detector(const DroneDetectorConfig& c) {
  if (c.backend == "yolo_onnx") return std::make_unique<YoloOnnxBoxDetector>(c.yolo);
  if (c.backend == "yolo") {
    const YoloDetectorParams p = yolo_params_for(c);
    if (c.yolo.model_path.empty() && !std::ifstream(p.model_path).good())
      throw std::runtime_error("drone detector: backend yolo: the shipped model '" + p.model_path +
                               "' is missing (train it with scripts/train_detector.py, see models/drone_yolo.md, "
                               "or set yolo_model_path)");
    return std::make_unique<YoloOnnxBoxDetector>(p);
  }
  if (c.backend == "classical") {
    ClassicalDetectorParams p = c.classical;
    p.min_depth = c.detector.depth_rule.min_depth;
    p.max_depth = c.detector.depth_rule.max_depth;
    return std::make_unique<ClassicalBoxDetector>(p);
  }
  throw std::runtime_error("drone detector: unknown backend '" + c.backend + "' (known: classical, yolo, yolo_onnx)");
}

}  // namespace swarmsight::perception
