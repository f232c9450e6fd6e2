# `swarmsight scenario check|params|fly`: the logic is a small library so the
# tests call it directly.
add_library(swarmsight_scenario_cli STATIC scenario_cli.cpp)
target_include_directories(swarmsight_scenario_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(swarmsight_scenario_cli PUBLIC swarmsight_world_sim swarmsight_cli_headers)
swarmsight_add_command(NAME scenario SOURCES scenario_command.cpp LIBS swarmsight_scenario_cli)

swarmsight_add_gtest(NAME scenario_cli_test
  SOURCES scenario_cli_test.cpp
  LIBS swarmsight_scenario_cli)
if(TARGET scenario_cli_test)
  # scenario_path() and friends, shared with the sim library's tests.
  target_include_directories(scenario_cli_test PRIVATE ${PROJECT_SOURCE_DIR}/components/sim/test)
endif()
