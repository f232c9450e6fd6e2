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
          test/container_config_test.cpp test/parameters_test.cpp
  LIBS swarmsight_runtime)
