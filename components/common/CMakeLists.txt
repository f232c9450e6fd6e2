# Header-mostly helpers with no DDS dependency: angles, chi-square, checks,
# validated parameter structs, the CLI subcommand registry. Every pure library
# may link this.
swarmsight_add_library(NAME swarmsight_common
  SOURCES src/chi2.cpp
  LIBS Eigen3::Eigen yaml-cpp)

# The registry lives in its own library linked into the executable once.
add_library(swarmsight_cli_api STATIC src/cli_registry.cpp)
target_include_directories(swarmsight_cli_api PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swarmsight_cli_api PUBLIC CLI11::CLI11)

swarmsight_add_gtest(NAME common_test
  SOURCES test/params_test.cpp test/chi2_test.cpp test/angles_test.cpp test/stream_watchdog_test.cpp
  LIBS swarmsight_common)
