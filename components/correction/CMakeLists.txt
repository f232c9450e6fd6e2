# Localization correction (namespace swarmsight::correction): VIO + drift ->
# corrected odometry and the frame tree (tf_frames), and the
# localization_corrector component.
swarmsight_add_library(NAME swarmsight_corrector SOURCES src/corrector.cpp src/tf_frames.cpp
  LIBS Eigen3::Eigen swarmsight_common)
# The camera mount (perception/camera_model.hpp, header only) for /tf_static,
# without linking the detector's OpenCV code.
target_include_directories(swarmsight_corrector PUBLIC
  $<TARGET_PROPERTY:swarmsight_drone_detector,INTERFACE_INCLUDE_DIRECTORIES>)
swarmsight_add_gtest(NAME corrector_test SOURCES test/corrector_test.cpp test/tf_frames_test.cpp
  LIBS swarmsight_corrector swarmsight_election)
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_component(NAME localization_corrector SOURCES localization_corrector_component.cpp
  LIBS swarmsight_corrector swarmsight_election)
swarmsight_add_gtest(NAME localization_corrector_component_test
  SOURCES test/localization_corrector_component_test.cpp
  LIBS swarmsight_test_support
  LABELS integration)
if(TARGET localization_corrector_component_test)
  add_dependencies(localization_corrector_component_test swarmsight swarmsight_component_localization_corrector)
endif()
