# Drift estimator (paper section IV): the pure swarm drift filter, pose
# history, identity association and the trace replay. No DDS here; the DDS
# component glue goes inside if(SWARMSIGHT_WITH_DDS) below when written.
swarmsight_add_library(NAME swarmsight_drift_filter
  SOURCES src/drift_filter.cpp src/pose_history.cpp src/association.cpp src/replay.cpp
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
swarmsight_add_gtest(NAME replay_test
  SOURCES test/replay_test.cpp
  LIBS swarmsight_drift_filter)

if(SWARMSIGHT_BUILD_BENCH)
  swarmsight_add_bench(SOURCES bench/drift_filter_bench.cpp LIBS swarmsight_drift_filter)
endif()

if(SWARMSIGHT_WITH_DDS)
  # drift_estimator_component.cpp and localization_corrector (lead) go here.
endif()
