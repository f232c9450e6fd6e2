# Perception (namespace swarmsight::perception): the drone detector (box
# backends, depth rule, noise model) and the camera simulator (renderer,
# geometric detections), each a pure library, and their two components:
# drone_detector (every drone with a camera) and camera_sim (the simulator
# container).

# ---------------------------------------------------------------------------
# Drone detector
# ---------------------------------------------------------------------------
# Drone detector, pure part: box backends (classical on depth, YOLOv8
# ONNX through cv::dnn), the paper's depth rule, the noise model. The DDS
# component (depth + gray + camera_info in, detections out) goes on top.
swarmsight_add_library(NAME swarmsight_drone_detector
  SOURCES
    src/association.cpp
    src/depth_rule.cpp
    src/classical_box_detector.cpp
    src/drone_detector.cpp
    src/drone_detector_config.cpp
    src/image_view.cpp
    src/yolo_onnx_box_detector.cpp
  LIBS swarmsight_common Eigen3::Eigen opencv_core opencv_imgproc opencv_dnn)
# `backend: yolo` runs the model committed under models/ (models/drone_yolo.md).
target_compile_definitions(swarmsight_drone_detector PRIVATE
  SWARMSIGHT_SHIPPED_YOLO_MODEL="${PROJECT_SOURCE_DIR}/models/drone_yolo.onnx")

swarmsight_add_gtest(NAME drone_detector_test
  SOURCES
    test/association_test.cpp
    test/depth_rule_test.cpp
    test/drone_detector_test.cpp
    test/image_view_test.cpp
    test/stamp_buffer_test.cpp
    test/yolo_onnx_box_detector_test.cpp
  LIBS swarmsight_drone_detector swarmsight_camera_sim)

# The DDS component: depth + gray + camera_info in, /swarm/detections out.
if(SWARMSIGHT_WITH_DDS)
  swarmsight_add_component(NAME drone_detector SOURCES drone_detector_component.cpp
    LIBS swarmsight_drone_detector)
  # Real container processes; the test renders the images with camera_sim.
  swarmsight_add_gtest(NAME drone_detector_component_test
    SOURCES test/drone_detector_component_test.cpp
    LIBS swarmsight_test_support swarmsight_drone_detector swarmsight_camera_sim
    LABELS integration)
  if(TARGET drone_detector_component_test)
    add_dependencies(drone_detector_component_test swarmsight swarmsight_component_drone_detector)
  endif()
endif()

# ---------------------------------------------------------------------------
# Camera simulator
# ---------------------------------------------------------------------------
# Camera simulator, pure part: renders depth + gray + drone-id images
# from a scene of tree cylinders and drone spheroids, and the fast geometric
# detection mode that skips rendering. The DDS component goes on top.
#
# The fast mode samples the drone detector's noise model and its tests run the
# image pipeline, so this library links swarmsight_drone_detector (pure too).
swarmsight_add_library(NAME swarmsight_camera_sim
  SOURCES
    src/camera_renderer.cpp
    src/detector_dataset.cpp
    src/detector_evaluation.cpp
    src/geometric_detections.cpp
    src/truth_table.cpp
  LIBS swarmsight_common swarmsight_drone_detector Eigen3::Eigen opencv_core)

# The scenario's forest as render cylinders (links the world simulator's pure core).
swarmsight_add_library(NAME swarmsight_camera_sim_world
  SOURCES src/scenario_scene.cpp
  LIBS swarmsight_camera_sim swarmsight_world_sim)

swarmsight_add_gtest(NAME camera_sim_test
  SOURCES
    test/camera_renderer_test.cpp
    test/detector_dataset_test.cpp
    test/geometric_detections_test.cpp
    test/forest_detection_test.cpp
    test/truth_table_test.cpp
    test/scenario_scene_test.cpp
  LIBS swarmsight_camera_sim swarmsight_camera_sim_world swarmsight_drone_detector opencv_imgproc)
if(TARGET camera_sim_test)
  # DatasetCommand runs `swarmsight perception dataset`.
  add_dependencies(camera_sim_test swarmsight)
endif()

# The shipped learned model (models/drone_yolo.onnx) through backend: yolo on
# committed rendered frames (test/data/learned_detector).
swarmsight_add_gtest(NAME learned_detector_test
  SOURCES test/learned_detector_test.cpp
  LIBS swarmsight_camera_sim swarmsight_drone_detector opencv_imgcodecs)

# The same forest test with many more scenes (ctest -L stress).
swarmsight_add_gtest(NAME camera_sim_stress_test
  SOURCES test/forest_detection_test.cpp
  LIBS swarmsight_camera_sim swarmsight_drone_detector
  LABELS stress
  TIMEOUT 600)
if(TARGET camera_sim_stress_test)
  target_compile_definitions(camera_sim_stress_test PRIVATE SWARMSIGHT_FOREST_SCENES=400)
endif()

# Calibration of the detection noise model against the renderer (see docs/perception.md).
add_executable(calibrate_detection_noise bench/calibrate_detection_noise.cpp)
target_link_libraries(calibrate_detection_noise PRIVATE swarmsight_camera_sim swarmsight_drone_detector)

swarmsight_add_bench(SOURCES bench/perception_bench.cpp
  LIBS swarmsight_camera_sim swarmsight_drone_detector)

# The DDS component: /sim/ground_truth in, one drone's depth + gray + camera_info out.
if(SWARMSIGHT_WITH_DDS)
  swarmsight_add_component(NAME camera_sim SOURCES camera_sim_component.cpp LIBS swarmsight_camera_sim_world)
  # Real containers: camera_sim in a simulator container, drone_detector in a drone container.
  swarmsight_add_gtest(NAME camera_sim_component_test
    SOURCES test/camera_sim_component_test.cpp
    LIBS swarmsight_test_support swarmsight_camera_sim_world
    LABELS integration)
  # 4 cameras + 4 detectors at 15 Hz: measured render times (ctest -L stress).
  swarmsight_add_gtest(NAME camera_sim_load_test
    SOURCES test/camera_sim_load_test.cpp
    LIBS swarmsight_test_support
    LABELS stress
    TIMEOUT 120)
  foreach(t camera_sim_component_test camera_sim_load_test)
    if(TARGET ${t})
      add_dependencies(${t} swarmsight swarmsight_component_camera_sim swarmsight_component_drone_detector)
    endif()
  endforeach()
endif()
