# Header-mostly helpers with no DDS dependency: angles, chi-square, checks,
# validated parameter structs, the one Status vocabulary. Every pure library
# may link this.
swarmsight_add_library(NAME swarmsight_common
  SOURCES src/chi2.cpp src/net_address.cpp
  LIBS Eigen3::Eigen yaml-cpp)

swarmsight_add_gtest(NAME common_test
  SOURCES test/params_test.cpp test/chi2_test.cpp test/angles_test.cpp test/stream_watchdog_test.cpp
          test/stamped_history_test.cpp test/status_test.cpp test/net_address_test.cpp test/leader_order_test.cpp test/latency_trace_test.cpp
  LIBS swarmsight_common)

# Installed with the SDK (swarmsight::common, linked by swarmsight::runtime).
target_include_directories(swarmsight_common PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(swarmsight_common PROPERTIES EXPORT_NAME common)
