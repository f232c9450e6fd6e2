# Integration, multi-process, stress and fault tests (unit tests sit beside the code).
add_library(swarmsight_test_support STATIC support/test_support.cpp support/test_domain.cpp
  support/synthetic_flight.cpp support/drone_player.cpp)
target_include_directories(swarmsight_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
# drift_filter: the synthetic flight's reference filter (synthetic_flight.hpp).
target_link_libraries(swarmsight_test_support PUBLIC swarmsight_runtime swarmsight_drift_filter Eigen3::Eigen)
target_compile_definitions(swarmsight_test_support PRIVATE
  SWARMSIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SWARMSIGHT_BINARY_DIR="${CMAKE_BINARY_DIR}")

# FAKE components, only for the loader tests; kept out of lib/swarmsight.
set(fake_dir ${CMAKE_BINARY_DIR}/tests/fake_components)
foreach(fake fake_throwing fake_misnamed)
  add_library(${fake} MODULE fakes/${fake}_component.cpp)
  target_link_libraries(${fake} PRIVATE swarmsight_runtime)
  set_target_properties(${fake} PROPERTIES OUTPUT_NAME swarmsight_${fake} PREFIX "lib"
    LIBRARY_OUTPUT_DIRECTORY ${fake_dir})
endforeach()
# A file that is not a shared library at all.
file(WRITE ${fake_dir}/libswarmsight_fake_corrupt.so "not an ELF file\n")

swarmsight_add_gtest(NAME container_load_test
  SOURCES integration/container_load_test.cpp
  LIBS swarmsight_test_support
  LABELS integration)
target_compile_definitions(container_load_test PRIVATE SWARMSIGHT_FAKE_COMPONENT_DIR="${fake_dir}")
add_dependencies(container_load_test fake_throwing fake_misnamed swarmsight_component_state_publisher
  swarmsight_component_swarm_monitor)

# On-demand subscriptions: only the active drift_estimator subscribes to detections.
swarmsight_add_gtest(NAME on_demand_subscription_test
  SOURCES integration/on_demand_subscription_test.cpp
  LIBS swarmsight_test_support
  LABELS integration)
add_dependencies(on_demand_subscription_test swarmsight_component_drift_estimator)

swarmsight_add_gtest(NAME multi_process_test
  SOURCES integration/multi_process_test.cpp
  LIBS swarmsight_test_support
  LABELS integration
  TIMEOUT 120)
add_dependencies(multi_process_test swarmsight fake_throwing)
target_compile_definitions(multi_process_test PRIVATE SWARMSIGHT_FAKE_COMPONENT_DIR="${fake_dir}")

# Test domains are locked per process (tests/support/test_domain.hpp).
swarmsight_add_gtest(NAME test_domain_test
  SOURCES integration/test_domain_test.cpp
  LIBS swarmsight_test_support
  LABELS unit)

# Code, @component blocks and docs/ports.md agree (issue 13 item 5).
swarmsight_add_gtest(NAME ports_docs_test
  SOURCES integration/ports_docs_test.cpp
  LIBS swarmsight_test_support
  LABELS integration)
add_dependencies(ports_docs_test swarmsight)

# Every tests/<area>/CMakeLists.txt (networking, interop, security, launch, ...)
# is picked up automatically, so a new test area never edits this file.
file(GLOB test_areas RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT test_areas)
foreach(area ${test_areas})
  get_filename_component(dir ${area} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
