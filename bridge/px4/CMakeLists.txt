# PX4 bridge (namespace swarmsight::px4, issue 20): a PX4 flight controller
# through its uXRCE-DDS agent (px4_msgs on the DDS graph, no ROS). Pure logic in
# src/ (frames NED/FRD <-> ENU/FLU, PX4 clock -> ours, the set-point gate), the
# px4_bridge component on top.
swarmsight_add_library(NAME swarmsight_px4 SOURCES src/frames.cpp src/clock_map.cpp src/setpoint_gate.cpp
  LIBS Eigen3::Eigen swarmsight_common)
swarmsight_add_gtest(NAME px4_bridge_test SOURCES test/frames_test.cpp test/clock_map_test.cpp
  test/setpoint_gate_test.cpp LIBS swarmsight_px4)
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_component(NAME px4_bridge SOURCES px4_bridge_component.cpp LIBS swarmsight_px4)
