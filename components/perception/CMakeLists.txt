# Drone detector, pure part (issue 5): box backends (classical on depth, YOLOv8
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
