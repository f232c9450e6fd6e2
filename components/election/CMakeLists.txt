# Leader election (namespace swarmsight::election): the pure rule over the
# discovered candidates, and the leader_election component.
swarmsight_add_library(NAME swarmsight_election SOURCES src/election.cpp LIBS swarmsight_common)
swarmsight_add_gtest(NAME election_test SOURCES test/election_test.cpp LIBS swarmsight_election)
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_component(NAME leader_election SOURCES leader_election_component.cpp LIBS swarmsight_election)
swarmsight_add_gtest(NAME leader_election_component_test
  SOURCES test/leader_election_component_test.cpp
  LIBS swarmsight_test_support
  LABELS integration
  TIMEOUT 120)
if(TARGET leader_election_component_test)
  add_dependencies(leader_election_component_test swarmsight swarmsight_component_leader_election)
endif()
