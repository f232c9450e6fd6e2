# Reliability tests of a launched swarm (issue 17, docs/reliability.md):
# the soak (RSS, CPU and drops of every container over a long flight) and the
# hostile peer (garbage on every topic the containers read).
add_library(swarmsight_swarm_watch STATIC swarm_watch.cpp)
target_link_libraries(swarmsight_swarm_watch PUBLIC swarmsight_test_support)
swarmsight_add_gtest(NAME swarm_watch_test SOURCES swarm_watch_test.cpp LIBS swarmsight_swarm_watch)

# 3 minutes of flight at 1x in the default suite.
swarmsight_add_gtest(NAME soak_test
  SOURCES soak_test.cpp
  LIBS swarmsight_swarm_watch nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 480)
# 30 minutes (label soak; `ctest -L soak`).
swarmsight_add_gtest(NAME soak_test_long
  SOURCES soak_test.cpp
  LIBS swarmsight_swarm_watch nlohmann_json::nlohmann_json
  LABELS soak
  TIMEOUT 4200)
if(TARGET soak_test)
  target_compile_definitions(soak_test_long PRIVATE SOAK_MINUTES=30)
  add_dependencies(soak_test swarmsight)
  add_dependencies(soak_test_long swarmsight)
endif()

# The hostile peer (~2.5 minutes: a 75 s flight at 1x, 40 s of attack).
swarmsight_add_gtest(NAME hostile_peer_test
  SOURCES hostile_peer_test.cpp hostile_peer.cpp
  LIBS swarmsight_swarm_watch nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 360)
if(TARGET hostile_peer_test)
  add_dependencies(hostile_peer_test swarmsight)
endif()
