# Known map (OctoMap) of one drone: pure library, no DDS.
swarmsight_add_library(NAME swarmsight_known_map
  SOURCES src/known_map.cpp src/cloud_decode.cpp
  LIBS swarmsight_common octomap octomath opencv_core Eigen3::Eigen)

# depth_insert_test renders real images with the camera simulator and finds
# the drone boxes with the real detector (both pure libraries).
swarmsight_add_gtest(NAME known_map_test
  SOURCES test/known_map_test.cpp test/cloud_decode_test.cpp test/depth_insert_test.cpp test/pose_history_test.cpp
  LIBS swarmsight_known_map swarmsight_camera_sim swarmsight_drone_detector)

if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
# The component reads images with the detector's wrap_image and camera model (pure).
swarmsight_add_component(NAME local_mapper SOURCES local_mapper_component.cpp
  LIBS swarmsight_known_map swarmsight_drone_detector)
# Real container (drone_detector + local_mapper); the map is read back from its .bt file.
swarmsight_add_gtest(NAME local_mapper_component_test
  SOURCES test/local_mapper_component_test.cpp
  LIBS swarmsight_test_support swarmsight_camera_sim octomap octomath
  LABELS integration)
if(TARGET local_mapper_component_test)
  add_dependencies(local_mapper_component_test swarmsight swarmsight_component_local_mapper
    swarmsight_component_drone_detector)
endif()
