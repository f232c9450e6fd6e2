#pragma once
// Everything the drone_detector component configures, as one flat YAML map:
// `backend`, the depth rule and noise model (DroneDetectorParams), the
// classical backend (`classical_*`), the YOLO backend (`yolo_*`) and the
// association gate. One struct, one params::load, one make_drone_detector.
#include <memory>
#include <string>

#include "swarmsight/common/params.hpp"
#include "swarmsight/perception/association.hpp"
#include "swarmsight/perception/classical_box_detector.hpp"
#include "swarmsight/perception/drone_detector.hpp"
#include "swarmsight/perception/yolo_onnx_box_detector.hpp"

namespace swarmsight::perception {

struct DroneDetectorConfig {
  std::string backend = "classical";
  DroneDetectorParams detector;
  ClassicalDetectorParams classical;
  YoloDetectorParams yolo;
  AssociationParams association;

  template <class V>
  void visit(V& v) {
    v("backend", backend, "",
      "box backend: classical (depth components), yolo (the shipped learned model, models/drone_yolo.onnx, unless "
      "yolo_model_path is set) or yolo_onnx (a YOLOv8 ONNX model at yolo_model_path)",
      params::one_of({"classical", "yolo", "yolo_onnx"}));
    detector.visit(v);
    classical.visit(v);
    yolo.visit(v);
    association.visit(v);
  }
  void check(params::Validator& v) const {
    detector.check(v);
    classical.check(v);
    if (backend == "yolo_onnx" && yolo.model_path.empty())
      v.fail_rule("yolo_model_path", "\"\"", "must be set when backend is yolo_onnx");
  }
};

/// The learned model shipped under models/ (scripts/train_detector.py,
/// models/drone_yolo.md): its path in the source tree and its input size.
std::string shipped_yolo_model_path();
inline constexpr int kShippedYoloInputWidth = 320;   ///< [px]
inline constexpr int kShippedYoloInputHeight = 256;  ///< [px] 240 + 2 x 8 letterbox rows

/// The YOLO parameters `backend: yolo` runs with: the shipped model and its
/// input size unless yolo_model_path names another model.
YoloDetectorParams yolo_params_for(const DroneDetectorConfig& c);

/// The configured backend; the classical one uses the depth rule's depth
/// range. Throws std::runtime_error (path + reason) when the YOLO model
/// cannot be used (also when the shipped model file is missing): call it at
/// start-up.
std::unique_ptr<BoxDetector> make_box_detector(const DroneDetectorConfig& c);

inline DroneDetector make_drone_detector(const DroneDetectorConfig& c, const CameraMount& mount) {
  return DroneDetector(c.detector, mount, make_box_detector(c));
}

}  // namespace swarmsight::perception
