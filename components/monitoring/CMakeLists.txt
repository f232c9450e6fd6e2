# Monitoring (namespace swarmsight::monitoring): what a drone hears of the
# swarm, and the swarm_monitor component (bring-up, tools).
swarmsight_add_library(NAME swarmsight_swarm_monitor_core SOURCES src/swarm_monitor.cpp LIBS swarmsight_common)
swarmsight_add_gtest(NAME swarm_monitor_test SOURCES test/swarm_monitor_test.cpp LIBS swarmsight_swarm_monitor_core)
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_component(NAME swarm_monitor SOURCES swarm_monitor_component.cpp LIBS swarmsight_swarm_monitor_core)
