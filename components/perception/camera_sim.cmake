# Camera simulator, pure part (issue 5): renders depth + gray + drone-id images
# from a scene of tree cylinders and drone spheroids, and the fast geometric
# detection mode that skips rendering. The DDS component goes on top.
#
# The fast mode samples the drone detector's noise model and its tests run the
# image pipeline, so this library links swarmsight_drone_detector (pure too).
swarmsight_add_library(NAME swarmsight_camera_sim
  SOURCES
    src/camera_renderer.cpp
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
    test/geometric_detections_test.cpp
    test/forest_detection_test.cpp
    test/truth_table_test.cpp
    test/scenario_scene_test.cpp
  LIBS swarmsight_camera_sim swarmsight_camera_sim_world swarmsight_drone_detector opencv_imgproc)
# The same forest test with many more scenes (ctest -L stress).
swarmsight_add_gtest(NAME camera_sim_stress_test
  SOURCES test/forest_detection_test.cpp
  LIBS swarmsight_camera_sim swarmsight_drone_detector
  LABELS stress
  TIMEOUT 600)
foreach(t camera_sim_test camera_sim_stress_test)
  if(TARGET ${t})
    target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../drone_detector/test)
  endif()
endforeach()
if(TARGET camera_sim_stress_test)
  target_compile_definitions(camera_sim_stress_test PRIVATE SWARMSIGHT_FOREST_SCENES=400)
endif()

# Calibration of the detection noise model against the renderer (see docs/perception.md).
add_executable(calibrate_detection_noise bench/calibrate_detection_noise.cpp)
target_link_libraries(calibrate_detection_noise PRIVATE swarmsight_camera_sim swarmsight_drone_detector)

swarmsight_add_bench(SOURCES bench/perception_bench.cpp
  LIBS swarmsight_camera_sim swarmsight_drone_detector)

swarmsight_add_command(NAME camera_snapshot SOURCES cli/camera_snapshot_command.cpp
  LIBS swarmsight_camera_sim swarmsight_drone_detector opencv_imgcodecs opencv_imgproc)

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
