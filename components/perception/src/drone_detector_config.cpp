#include "swarmsight/perception/drone_detector_config.hpp"

#include <stdexcept>

namespace swarmsight::perception {

std::unique_ptr<BoxDetector> make_box_detector(const DroneDetectorConfig& c) {
  if (c.backend == "yolo_onnx") return std::make_unique<YoloOnnxBoxDetector>(c.yolo);
  if (c.backend == "classical") {
    ClassicalDetectorParams p = c.classical;
    p.min_depth = c.detector.depth_rule.min_depth;
    p.max_depth = c.detector.depth_rule.max_depth;
    return std::make_unique<ClassicalBoxDetector>(p);
  }
  throw std::runtime_error("drone detector: unknown backend '" + c.backend + "' (known: classical, yolo_onnx)");
}

}  // namespace swarmsight::perception
