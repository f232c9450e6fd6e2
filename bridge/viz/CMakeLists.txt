# viz bridge (namespace swarmsight::viz): swarm states, drift covariances and
# observation tasks as visualization_msgs/MarkerArray on /swarm/markers for
# rviz2 / Foxglove. The marker builder is pure (types from swarmsight_msgs).
swarmsight_add_library(NAME swarmsight_viz_markers SOURCES src/marker_builder.cpp
  LIBS swarmsight_msgs swarmsight_common Eigen3::Eigen)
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
