# Observation executor (every drone): validity checks and the turn/hold/return
# state machine. Pure library, no DDS.
swarmsight_add_library(NAME swarmsight_observation_executor
  SOURCES src/validity_checks.cpp src/observation_executor.cpp
  LIBS swarmsight_common swarmsight_known_map swarmsight_yaw_planner Eigen3::Eigen)

swarmsight_add_gtest(NAME observation_executor_test
  SOURCES test/validity_checks_test.cpp test/observation_executor_test.cpp
          test/planner_executor_loop_test.cpp
  LIBS swarmsight_observation_executor)

# Who may issue tasks (pure, header only): its own test target, apart from the state machine's.
swarmsight_add_gtest(NAME task_issuer_test SOURCES test/task_issuer_test.cpp
  LIBS swarmsight_observation_executor)

swarmsight_add_gtest(NAME planner_docs_test
  SOURCES test/planner_docs_test.cpp
  LIBS swarmsight_observation_executor)

swarmsight_add_bench(SOURCES bench/validity_bench.cpp LIBS swarmsight_observation_executor)

if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_component(NAME observation_executor SOURCES observation_executor_component.cpp
  LIBS swarmsight_observation_executor swarmsight_election)
