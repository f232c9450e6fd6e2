# Helpers shared by every folder. Folders register what they contribute
# (components, CLI subcommands, benchmark sources) through these functions, so
# adding a component never means editing a central list.

# swarmsight_add_library(NAME <target> SOURCES ... [LIBS ...] [INCLUDE_DIRS ...])
# A static, position-independent library with pure logic (no DDS).
function(swarmsight_add_library)
  cmake_parse_arguments(A "" "NAME" "SOURCES;LIBS;INCLUDE_DIRS" ${ARGN})
  add_library(${A_NAME} STATIC ${A_SOURCES})
  target_link_libraries(${A_NAME} PUBLIC ${A_LIBS})
  if(A_INCLUDE_DIRS)
    target_include_directories(${A_NAME} PUBLIC $<BUILD_INTERFACE:${A_INCLUDE_DIRS}>)
  else()
    target_include_directories(${A_NAME} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  endif()
endfunction()

# swarmsight_add_component(NAME <name> SOURCES ... [LIBS ...])
# Builds libswarmsight_<name>.so, loadable by the container by the name <name>
# (the sources must use SWARMSIGHT_REGISTER_COMPONENT).
function(swarmsight_add_component)
  cmake_parse_arguments(A "" "NAME" "SOURCES;LIBS" ${ARGN})
  set(target swarmsight_component_${A_NAME})
  add_library(${target} MODULE ${A_SOURCES})
  target_link_libraries(${target} PRIVATE swarmsight_runtime ${A_LIBS})
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME swarmsight_${A_NAME}
    PREFIX "lib"
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/swarmsight
    # Installed next to the other components in <prefix>/lib/swarmsight; the
    # runtime and message libraries are one folder up.
    INSTALL_RPATH "$ORIGIN/..")
  install(TARGETS ${target} LIBRARY DESTINATION ${SWARMSIGHT_INSTALL_COMPONENTDIR} COMPONENT runtime)
  set_property(GLOBAL APPEND PROPERTY SWARMSIGHT_COMPONENT_TARGETS ${target})
endfunction()

# swarmsight_add_command(NAME <subcommand> SOURCES ... [LIBS ...])
# Adds a `swarmsight <subcommand>`; the sources register it with
# SWARMSIGHT_REGISTER_COMMAND (apps/main/include/swarmsight/apps/cli.hpp).
function(swarmsight_add_command)
  cmake_parse_arguments(A "" "NAME" "SOURCES;LIBS" ${ARGN})
  set(target swarmsight_cmd_${A_NAME})
  add_library(${target} OBJECT ${A_SOURCES})
  target_link_libraries(${target} PUBLIC swarmsight_cli_api ${A_LIBS})
  set_property(GLOBAL APPEND PROPERTY SWARMSIGHT_COMMAND_TARGETS ${target})
endfunction()

# swarmsight_add_gtest(NAME <test> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s])
# Tests labelled integration/stress/fault use real DDS participants and
# processes; they take the "dds" resource lock so ctest -j never runs two at once
# (each test also picks its own DDS domain, see tests/support).
function(swarmsight_add_gtest)
  if(NOT SWARMSIGHT_BUILD_TESTS)
    return()
  endif()
  # PROPERTIES: more ctest properties of every discovered test (e.g. FIXTURES_REQUIRED x).
  cmake_parse_arguments(A "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS;PROPERTIES" ${ARGN})
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 120)
  endif()
  if(NOT A_LABELS)
    set(A_LABELS unit)
  endif()
  add_executable(${A_NAME} ${A_SOURCES})
  target_link_libraries(${A_NAME} PRIVATE ${A_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  set_target_properties(${A_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_compile_definitions(${A_NAME} PRIVATE
    SWARMSIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SWARMSIGHT_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set(lock "")
  if(A_LABELS MATCHES "integration|stress|fault")
    set(lock RESOURCE_LOCK dds)
  endif()
  gtest_discover_tests(${A_NAME}
    DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    PROPERTIES LABELS "${A_LABELS}" TIMEOUT ${A_TIMEOUT} ${lock} ${A_PROPERTIES})
endfunction()

# swarmsight_add_bench(SOURCES ... [LIBS ...]): sources for build/bin/swarmsight_bench.
function(swarmsight_add_bench)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  foreach(s ${A_SOURCES})
    get_filename_component(abs ${s} ABSOLUTE)
    set_property(GLOBAL APPEND PROPERTY SWARMSIGHT_BENCH_SOURCES ${abs})
  endforeach()
  set_property(GLOBAL APPEND PROPERTY SWARMSIGHT_BENCH_LIBS ${A_LIBS})
endfunction()

function(swarmsight_finalize_cli)
  get_property(cmds GLOBAL PROPERTY SWARMSIGHT_COMMAND_TARGETS)
  add_executable(swarmsight ${PROJECT_SOURCE_DIR}/apps/main/src/cli_main.cpp)
  target_link_libraries(swarmsight PRIVATE swarmsight_cli_api)
  target_compile_definitions(swarmsight PRIVATE SWARMSIGHT_VERSION="${PROJECT_VERSION}")
  foreach(c ${cmds})
    target_sources(swarmsight PRIVATE $<TARGET_OBJECTS:${c}>)
    target_link_libraries(swarmsight PRIVATE ${c})
  endforeach()
  # The container loads components from ../lib/swarmsight relative to itself.
  get_property(comps GLOBAL PROPERTY SWARMSIGHT_COMPONENT_TARGETS)
  if(comps)
    add_dependencies(swarmsight ${comps})
  endif()
  set_target_properties(swarmsight PROPERTIES INSTALL_RPATH "$ORIGIN/../${SWARMSIGHT_INSTALL_LIBDIR}")
  install(TARGETS swarmsight RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endfunction()

function(swarmsight_finalize_bench)
  get_property(srcs GLOBAL PROPERTY SWARMSIGHT_BENCH_SOURCES)
  get_property(libs GLOBAL PROPERTY SWARMSIGHT_BENCH_LIBS)
  if(NOT srcs)
    return()
  endif()
  add_executable(swarmsight_bench ${srcs})
  target_link_libraries(swarmsight_bench PRIVATE ${libs} benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(swarmsight_bench PRIVATE
    SWARMSIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SWARMSIGHT_BINARY_DIR="${CMAKE_BINARY_DIR}")
endfunction()
