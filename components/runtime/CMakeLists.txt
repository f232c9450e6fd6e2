# Component runtime: component API, registry/loader, executor, clock,
# QoS presets, participant set-up, container, process supervision.
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()

# Shared: the container and every component .so must see one registry, one
# type support and one spdlog registry.
add_library(swarmsight_runtime SHARED
  src/clock.cpp
  src/component.cpp
  src/container.cpp
  src/discovery.cpp
  src/executor.cpp
  src/logging.cpp
  src/parameter_server.cpp
  src/parameters.cpp
  src/participant.cpp
  src/process_group.cpp
  src/qos.cpp
  src/registry.cpp
  src/ros_discovery.cpp
  src/rosout.cpp
  src/status_throttle.cpp
  src/topics.cpp)
target_include_directories(swarmsight_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(swarmsight_runtime PUBLIC swarmsight_msgs swarmsight_common fastrtps fastcdr
  spdlog::spdlog yaml-cpp Threads::Threads ${CMAKE_DL_LIBS})
# Components find the runtime and message libraries next to the executable.
set_target_properties(swarmsight_runtime PROPERTIES BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN"
  EXPORT_NAME runtime)

swarmsight_add_gtest(NAME runtime_test
  SOURCES test/qos_test.cpp test/topics_test.cpp test/executor_test.cpp test/participant_test.cpp
          test/container_config_test.cpp test/parameters_test.cpp test/discovery_hub_test.cpp
          test/status_throttle_test.cpp
  LIBS swarmsight_runtime)

# The component author's header includes no Fast DDS (issue 13): DDS entities are
# forward-declared in component.hpp. The generated message types include Fast DDS's
# header-only fixed_size_string (fastddsgen output), the one header allowed.
add_test(NAME component_header_has_no_fastdds
  COMMAND ${CMAKE_COMMAND} -DCOMPILER=${CMAKE_CXX_COMPILER} -DHEADER=swarmsight/component.hpp
          "-DINCLUDES=$<JOIN:$<TARGET_PROPERTY:swarmsight_runtime,INCLUDE_DIRECTORIES>,|>"
          "-DFORBID=/(fastdds|fastrtps)/" "-DALLOW=/fastrtps/utils/fixed_size_string\\.hpp$"
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/header_closure -P ${PROJECT_SOURCE_DIR}/cmake/check_header_closure.cmake)
