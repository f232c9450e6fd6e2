# Drift estimator (paper section IV): the pure swarm drift filter, pose
# history, identity association, the leader's detection handling shared with
# the bag replay (LeaderFusion) and the trace replay. No DDS here; the DDS
# component glue goes inside if(SWARMSIGHT_WITH_DDS) below when written.
swarmsight_add_library(NAME swarmsight_drift_filter
  SOURCES src/drift_filter.cpp src/pose_history.cpp src/swarm_pose_history.cpp src/association.cpp
    src/leader_fusion.cpp
    src/replay.cpp
  LIBS swarmsight_common Eigen3::Eigen nlohmann_json::nlohmann_json yaml-cpp)

swarmsight_add_command(NAME replay
  SOURCES src/replay_command.cpp
  LIBS swarmsight_drift_filter)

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
swarmsight_add_gtest(NAME replay_test
  SOURCES test/replay_test.cpp
  LIBS swarmsight_drift_filter)

if(SWARMSIGHT_BUILD_TESTS)
  # The CLI end to end: the sample trace (skipped if the shared data is absent)
  # and a malformed trace (exit code 2, error naming the line).
  set(sample ${PROJECT_SOURCE_DIR}/../shared/data/replay/sample_trace.jsonl)
  add_test(NAME replay_cli_sample_trace
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:swarmsight> -DTRACE=${sample} -DRC=0
            "-DEXPECT=\"updates_applied\":158" -P ${CMAKE_CURRENT_SOURCE_DIR}/test/run_replay_cli.cmake)
  add_test(NAME replay_cli_malformed_line_exits_2
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:swarmsight>
            -DTRACE=${CMAKE_CURRENT_SOURCE_DIR}/test/data/malformed_trace.jsonl -DRC=2
            "-DEXPECT=line 2: odometry: missing 'drone'" -P ${CMAKE_CURRENT_SOURCE_DIR}/test/run_replay_cli.cmake)
  add_test(NAME replay_cli_deeply_nested_line_exits_2
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:swarmsight> -DTRACE=${CMAKE_CURRENT_BINARY_DIR}/deep_trace.jsonl
            -DDEEP=300000 -DRC=2 "-DEXPECT=line 2: JSON nested deeper than 32 levels"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/test/run_replay_cli.cmake)
  set_tests_properties(replay_cli_sample_trace replay_cli_malformed_line_exits_2
    replay_cli_deeply_nested_line_exits_2 PROPERTIES
    LABELS unit TIMEOUT 60 SKIP_REGULAR_EXPRESSION "SKIP:")
endif()

if(SWARMSIGHT_BUILD_BENCH)
  swarmsight_add_bench(SOURCES bench/drift_filter_bench.cpp LIBS swarmsight_drift_filter)
endif()

if(SWARMSIGHT_WITH_DDS)
  # The leader's DDS component (docs/algorithms_drift_filter.md, "Component").
  swarmsight_add_component(NAME drift_estimator
    SOURCES drift_estimator_component.cpp
    LIBS swarmsight_drift_filter)
  target_include_directories(swarmsight_component_drift_estimator PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  swarmsight_add_gtest(NAME drift_estimator_component_test
    SOURCES test/drift_estimator_component_test.cpp
    LIBS swarmsight_test_support swarmsight_drift_filter
    LABELS integration
    TIMEOUT 180)
  if(TARGET drift_estimator_component_test)
    target_include_directories(drift_estimator_component_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    add_dependencies(drift_estimator_component_test swarmsight swarmsight_component_drift_estimator)
  endif()
endif()
