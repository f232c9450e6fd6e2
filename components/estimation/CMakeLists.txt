# Estimation (namespace swarmsight::estimation, paper section IV): the pure
# swarm drift filter, pose histories, identity association, the leader's
# detection handling shared with the bag replay (LeaderFusion) and the trace
# replay; the drift_estimator component (DDS glue) at the end.
swarmsight_add_library(NAME swarmsight_drift_filter
  SOURCES src/drift_filter.cpp src/pose_history.cpp src/swarm_pose_history.cpp src/association.cpp
    src/leader_fusion.cpp src/drift_send_policy.cpp
    src/replay.cpp
  LIBS swarmsight_common Eigen3::Eigen nlohmann_json::nlohmann_json yaml-cpp)

swarmsight_add_gtest(NAME drift_filter_test
  SOURCES test/drift_filter_test.cpp
  LIBS swarmsight_drift_filter)
swarmsight_add_gtest(NAME drift_filter_stress_test
  SOURCES test/drift_filter_stress_test.cpp
  LIBS swarmsight_drift_filter
  LABELS stress TIMEOUT 600)
swarmsight_add_gtest(NAME pose_history_test
  SOURCES test/pose_history_test.cpp
  LIBS swarmsight_drift_filter)
swarmsight_add_gtest(NAME association_test
  SOURCES test/association_test.cpp
  LIBS swarmsight_drift_filter)
swarmsight_add_gtest(NAME leader_fusion_test
  SOURCES test/leader_fusion_test.cpp
  LIBS swarmsight_drift_filter)
swarmsight_add_gtest(NAME drift_send_policy_test
  SOURCES test/drift_send_policy_test.cpp
  LIBS swarmsight_drift_filter)
swarmsight_add_gtest(NAME replay_test
  SOURCES test/replay_test.cpp
  LIBS swarmsight_drift_filter)

if(SWARMSIGHT_BUILD_BENCH)
  swarmsight_add_bench(SOURCES bench/drift_filter_bench.cpp LIBS swarmsight_drift_filter)
endif()

if(SWARMSIGHT_WITH_DDS)
  # Conversions between the filter's types and swarmsight_msgs (fusion_msg.hpp,
  # snapshot_msg.hpp): used by the component, the bag replay and tests.
  add_library(swarmsight_estimation_msg INTERFACE)
  target_link_libraries(swarmsight_estimation_msg INTERFACE swarmsight_drift_filter swarmsight_msgs)

  # The leader's DDS component (docs/algorithms_drift_filter.md, "Component").
  swarmsight_add_component(NAME drift_estimator
    SOURCES drift_estimator_component.cpp
    LIBS swarmsight_estimation_msg swarmsight_election)
  swarmsight_add_gtest(NAME drift_estimator_component_test
    SOURCES test/drift_estimator_component_test.cpp
    LIBS swarmsight_test_support swarmsight_estimation_msg
    LABELS integration
    TIMEOUT 180)
  if(TARGET drift_estimator_component_test)
    add_dependencies(drift_estimator_component_test swarmsight swarmsight_component_drift_estimator)
  endif()
endif()
