# Active yaw planner (leader side): pure library, no DDS.
swarmsight_add_library(NAME swarmsight_yaw_planner
  SOURCES src/yaw_geometry.cpp src/yaw_planner.cpp
  LIBS swarmsight_common Eigen3::Eigen)

swarmsight_add_gtest(NAME yaw_planner_test
  SOURCES test/yaw_geometry_test.cpp test/yaw_planner_test.cpp
  LIBS swarmsight_yaw_planner)

swarmsight_add_bench(SOURCES bench/yaw_planner_bench.cpp LIBS swarmsight_yaw_planner)

if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_component(NAME yaw_planner SOURCES yaw_planner_component.cpp
  LIBS swarmsight_yaw_planner swarmsight_drift_filter)

# FAKE drift filter for the integration tests only: built into its own folder
# (found through SWARMSIGHT_COMPONENT_PATH), never into lib/swarmsight.
set(planner_fake_dir ${CMAKE_BINARY_DIR}/tests/planner_fake_components)
add_library(planner_fake_drift_filter MODULE test/fake_drift_filter_component.cpp)
target_link_libraries(planner_fake_drift_filter PRIVATE swarmsight_runtime swarmsight_drift_filter)
set_target_properties(planner_fake_drift_filter PROPERTIES OUTPUT_NAME swarmsight_fake_drift_filter PREFIX "lib"
  LIBRARY_OUTPUT_DIRECTORY ${planner_fake_dir})

swarmsight_add_gtest(NAME planner_components_test
  SOURCES test/planner_components_test.cpp
  LIBS swarmsight_test_support swarmsight_known_map
  LABELS integration TIMEOUT 120)
if(TARGET planner_components_test)
  target_compile_definitions(planner_components_test PRIVATE PLANNER_FAKE_COMPONENT_DIR="${planner_fake_dir}")
  add_dependencies(planner_components_test swarmsight planner_fake_drift_filter swarmsight_component_yaw_planner
    swarmsight_component_observation_executor swarmsight_component_local_mapper)
endif()
