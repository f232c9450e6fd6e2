# In-process closed loop (no DDS): SimWorld + the real DriftFilter, YawPlanner
# and ObservationExecutor; `swarmsight simulate` (docs/simulation.md).
swarmsight_add_library(NAME swarmsight_closed_loop
  SOURCES src/closed_loop.cpp src/simulate_cli.cpp
  LIBS swarmsight_world_sim swarmsight_drift_filter swarmsight_yaw_planner swarmsight_observation_executor
       swarmsight_known_map swarmsight_cli_headers)

swarmsight_add_command(NAME simulate SOURCES src/simulate_command.cpp LIBS swarmsight_closed_loop)

swarmsight_add_gtest(NAME closed_loop_runner_test
  SOURCES test/closed_loop_runner_test.cpp
  LIBS swarmsight_closed_loop
  TIMEOUT 240)
if(TARGET closed_loop_runner_test)
  target_compile_definitions(closed_loop_runner_test PRIVATE SWARMSIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
