# What a ROS 2 user reaches for on a running container (issue 15): /rosout, the parameter
# services and /parameter_events, type hashes in USER_DATA, over real DDS between a real
# `swarmsight container` process and this test's own participant.
set(planner_fake_dir ${CMAKE_BINARY_DIR}/tests/planner_fake_components)
swarmsight_add_gtest(NAME ros2_graph_test
  SOURCES ros2_graph_test.cpp
  LIBS swarmsight_test_support
  LABELS integration TIMEOUT 180)
if(TARGET ros2_graph_test)
  target_compile_definitions(ros2_graph_test PRIVATE PLANNER_FAKE_COMPONENT_DIR="${planner_fake_dir}")
  add_dependencies(ros2_graph_test swarmsight planner_fake_drift_filter swarmsight_component_yaw_planner
    swarmsight_component_state_publisher)
endif()
