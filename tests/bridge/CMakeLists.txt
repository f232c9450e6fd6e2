# ROS 2 interoperation (issue 8): topic remapping and ros_discovery_info.
swarmsight_add_gtest(NAME bridge_unit_test
  SOURCES remap_config_test.cpp ros_discovery_unit_test.cpp
  LIBS swarmsight_runtime)

swarmsight_add_gtest(NAME bridge_dds_test
  SOURCES remap_dds_test.cpp ros_discovery_dds_test.cpp
  LIBS swarmsight_test_support
  LABELS integration
  TIMEOUT 60)
# drone_real.yaml and drone_px4.yaml load every on-drone component.
add_dependencies(bridge_dds_test swarmsight swarmsight_component_state_publisher swarmsight_component_swarm_monitor
  swarmsight_component_localization_corrector swarmsight_component_leader_election
  swarmsight_component_drone_detector swarmsight_component_local_mapper swarmsight_component_drift_estimator
  swarmsight_component_yaw_planner swarmsight_component_observation_executor swarmsight_component_px4_bridge)
