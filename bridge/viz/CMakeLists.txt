# viz bridge (issue 8): swarm states, drift covariances and observation tasks as
# visualization_msgs/MarkerArray on /swarm/markers for rviz2 / Foxglove.
add_library(swarmsight_viz_markers STATIC marker_builder.cpp)
target_include_directories(swarmsight_viz_markers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(swarmsight_viz_markers PUBLIC swarmsight_msgs swarmsight_common Eigen3::Eigen)
set_target_properties(swarmsight_viz_markers PROPERTIES POSITION_INDEPENDENT_CODE ON)
swarmsight_add_gtest(NAME viz_markers_test SOURCES test/marker_builder_test.cpp LIBS swarmsight_viz_markers)
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_component(NAME viz_bridge SOURCES viz_bridge_component.cpp LIBS swarmsight_viz_markers)
swarmsight_add_gtest(NAME viz_bridge_component_test
  SOURCES test/viz_bridge_component_test.cpp
  LIBS swarmsight_test_support
  LABELS integration)
if(TARGET viz_bridge_component_test)
  add_dependencies(viz_bridge_component_test swarmsight swarmsight_component_viz_bridge)
endif()
