# Record and replay (issue 8 item 3): rosbag2 bags (sqlite3 .db3 + metadata.yaml)
# written by `swarmsight record`, read by `swarmsight bag info|replay`, ros2 bag
# and Foxglove. docs/recording.md.
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
find_package(SQLite3 REQUIRED)  # Debian libsqlite3-dev

# The bag format: sqlite3 + yaml-cpp only (no DDS).
add_library(swarmsight_bag STATIC src/bag.cpp)
target_include_directories(swarmsight_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swarmsight_bag PUBLIC SQLite::SQLite3 yaml-cpp)
set_target_properties(swarmsight_bag PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The DDS recorder and the filter replay of a bag.
add_library(swarmsight_recorder STATIC src/recorder.cpp src/bag_replay.cpp)
target_include_directories(swarmsight_recorder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  # drift_estimator_params.hpp: the replay loads the live component's parameter list.
  PRIVATE ${PROJECT_SOURCE_DIR}/components/drift_estimator)
target_link_libraries(swarmsight_recorder PUBLIC swarmsight_bag swarmsight_runtime swarmsight_drift_filter
  nlohmann_json::nlohmann_json)

swarmsight_add_command(NAME record SOURCES cli/record_command.cpp LIBS swarmsight_recorder)
swarmsight_add_command(NAME bag SOURCES cli/bag_command.cpp LIBS swarmsight_recorder)

# test support: sqlite_rows.hpp and the synthetic flight (tests/support).
swarmsight_add_gtest(NAME bag_test SOURCES test/bag_test.cpp LIBS swarmsight_recorder swarmsight_test_support)
swarmsight_add_gtest(NAME bag_replay_test SOURCES test/bag_replay_test.cpp
  LIBS swarmsight_recorder swarmsight_test_support)
# The CLI on files that are not (whole) bags: exit 2 naming the file (issue 17).
swarmsight_add_gtest(NAME bag_cli_test SOURCES test/bag_cli_test.cpp
  LIBS swarmsight_recorder swarmsight_test_support TIMEOUT 120)
if(TARGET bag_cli_test)
  add_dependencies(bag_cli_test swarmsight)
endif()
