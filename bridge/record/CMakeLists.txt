# Record and replay (issue 8 item 3): rosbag2 bags (sqlite3 .db3 + metadata.yaml)
# written by `swarmsight record`, read by `swarmsight bag info|replay`, ros2 bag
# and Foxglove. docs/recording.md.
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
find_package(SQLite3 REQUIRED)  # Debian libsqlite3-dev
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # Debian libzstd-dev: MCAP chunk compression
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)    # Debian liblz4-dev: reading lz4 MCAP chunks

# The bag formats: sqlite3 and MCAP (zstd/lz4), yaml-cpp, the message definitions; no DDS.
add_library(swarmsight_bag STATIC src/bag.cpp src/mcap.cpp)
target_include_directories(swarmsight_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swarmsight_bag PUBLIC SQLite::SQLite3 yaml-cpp PRIVATE PkgConfig::ZSTD PkgConfig::LZ4
  swarmsight_msg_definitions)
set_target_properties(swarmsight_bag PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The DDS recorder and the filter replay of a bag.
add_library(swarmsight_recorder STATIC src/recorder.cpp src/bag_replay.cpp)
target_include_directories(swarmsight_recorder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# swarmsight_estimation_msg: the live component's parameter list and message
# conversions, so the replay fuses exactly as the leader does.
target_link_libraries(swarmsight_recorder PUBLIC swarmsight_bag swarmsight_runtime swarmsight_estimation_msg
  nlohmann_json::nlohmann_json)

# test support: sqlite_rows.hpp and the synthetic flight (tests/support).
swarmsight_add_gtest(NAME bag_test SOURCES test/bag_test.cpp LIBS swarmsight_recorder swarmsight_test_support)
swarmsight_add_gtest(NAME mcap_test SOURCES test/mcap_test.cpp
  LIBS swarmsight_recorder swarmsight_test_support swarmsight_msg_definitions
  PROPERTIES FIXTURES_REQUIRED record_npm_readers)  # tests/record/CMakeLists.txt
swarmsight_add_gtest(NAME bag_replay_test SOURCES test/bag_replay_test.cpp
  LIBS swarmsight_recorder swarmsight_test_support)
# The CLI on files that are not (whole) bags: exit 2 naming the file (issue 17).
swarmsight_add_gtest(NAME bag_cli_test SOURCES test/bag_cli_test.cpp
  LIBS swarmsight_recorder swarmsight_test_support TIMEOUT 120)
if(TARGET bag_cli_test)
  add_dependencies(bag_cli_test swarmsight)
endif()
