# ROS 2 interoperation (issue 8): topic remapping and ros_discovery_info.
swarmsight_add_gtest(NAME bridge_unit_test
  SOURCES remap_config_test.cpp ros_discovery_unit_test.cpp
  LIBS swarmsight_runtime)

swarmsight_add_gtest(NAME bridge_dds_test
  SOURCES remap_dds_test.cpp ros_discovery_dds_test.cpp
  LIBS swarmsight_test_support
  LABELS integration
  TIMEOUT 60)
add_dependencies(bridge_dds_test swarmsight_component_state_publisher swarmsight_component_swarm_monitor)
