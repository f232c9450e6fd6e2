# foxglove_bridge end to end (issue 16 item 4, docs/ros2.md "Foxglove"): a real
# container with the bridge, a DDS test participant publishing, and Foxglove's
# own npm client (pinned, installed by the fixture) decoding what it serves.
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
if(SWARMSIGHT_BUILD_TESTS)
  add_test(NAME foxglove_npm_clients
    COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DDEST=${CMAKE_BINARY_DIR}/npm_foxglove
            "-DWHAT=@foxglove/ws-protocol client" -P ${PROJECT_SOURCE_DIR}/cmake/npm_ci.cmake)
  set_tests_properties(foxglove_npm_clients PROPERTIES FIXTURES_SETUP foxglove_npm_clients LABELS integration
    TIMEOUT 300 SKIP_REGULAR_EXPRESSION "SKIP:")
endif()
swarmsight_add_gtest(NAME foxglove_bridge_test
  SOURCES foxglove_bridge_test.cpp
  LIBS swarmsight_test_support nlohmann_json::nlohmann_json
  LABELS integration
  TIMEOUT 180
  PROPERTIES FIXTURES_REQUIRED foxglove_npm_clients)
if(TARGET foxglove_bridge_test)
  add_dependencies(foxglove_bridge_test swarmsight swarmsight_component_foxglove_bridge)
endif()
