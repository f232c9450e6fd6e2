# Tests of `swarmsight launch` (docs/simulation.md, "Multi-process launch").
# launch_plan_test: pure config generation and the mode-report JSON (unit).
# launch_test: real launcher runs (sim + drone containers over DDS), each well under a minute.
swarmsight_add_gtest(NAME launch_plan_test
  SOURCES launch_plan_test.cpp
  LIBS swarmsight_launch_plan swarmsight_world_sim_io swarmsight_runtime swarmsight_test_support
  TIMEOUT 60)

swarmsight_add_gtest(NAME launch_test
  SOURCES launch_test.cpp
  LIBS swarmsight_test_support nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 240)
if(TARGET launch_test)
  add_dependencies(launch_test swarmsight)
endif()

swarmsight_add_gtest(NAME world_sim_component_test
  SOURCES world_sim_component_test.cpp
  LIBS swarmsight_test_support nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 120)
if(TARGET world_sim_component_test)
  add_dependencies(world_sim_component_test swarmsight)
endif()
