# `swarmsight launch`: the multi-process run of a scenario (docs/simulation.md,
# "Multi-process launch"). launch_plan is the pure config generation.
swarmsight_add_library(NAME swarmsight_launch_plan
  SOURCES src/launch_plan.cpp
  LIBS swarmsight_world_sim swarmsight_observation_executor yaml-cpp)

if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_command(NAME launch SOURCES src/launch_cli.cpp
  LIBS swarmsight_launch_plan swarmsight_world_sim_io swarmsight_runtime CLI11::CLI11)
