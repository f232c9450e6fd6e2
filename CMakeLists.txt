cmake_minimum_required(VERSION 3.24)
project(swarmsight VERSION 0.1.0 LANGUAGES CXX C)

# ---------------------------------------------------------------------------
# Build settings
# ---------------------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Components are shared libraries loaded with dlopen; every static helper
# library they link must therefore be position independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/static)

option(SWARMSIGHT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SWARMSIGHT_BUILD_BENCH "Build the Google Benchmark binary" ON)
# OFF builds only the pure libraries (no Fast DDS): for working on algorithms
# on a machine without Fast DDS. The product always builds with ON.
option(SWARMSIGHT_WITH_DDS "Build the IDL types, runtime, components and bridge" ON)

option(SWARMSIGHT_NATIVE "Optimise for the build machine's CPU (-march=native); turn off for portable packages" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)

# Sanitizer builds (docs/reliability.md, "Fuzzing and sanitizers"): e.g.
# -DSWARMSIGHT_SANITIZE=address,undefined or =thread, in a build folder of its
# own (scripts/test.sh, scripts/sanitize.sh). Every report aborts the test.
set(SWARMSIGHT_SANITIZE "" CACHE STRING "Sanitizers to build with (-fsanitize=...), empty = none")
if(SWARMSIGHT_SANITIZE)
  add_compile_options(-fsanitize=${SWARMSIGHT_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=${SWARMSIGHT_SANITIZE} -fno-sanitize-recover=all)
endif()
# libFuzzer harnesses (tests/fuzz, scripts/fuzz.sh): clang only. Everything is
# instrumented for coverage plus ASan + UBSan; the harnesses link libFuzzer's
# main. Without this option the same harnesses build as plain corpus-replay
# executables in the normal test suite.
option(SWARMSIGHT_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang)" OFF)
if(SWARMSIGHT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SWARMSIGHT_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SWARMSIGHT_NATIVE)
  add_compile_options(-march=native)
endif()

# ---------------------------------------------------------------------------
# Dependencies: all from Debian 12 packages (see docs/dependencies.md)
# ---------------------------------------------------------------------------
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc dnn imgcodecs)
find_package(octomap REQUIRED)
if(SWARMSIGHT_WITH_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps 2.9 REQUIRED)
  find_program(FASTDDSGEN fastddsgen REQUIRED)
endif()

# Install layout: the container finds components in <dir of swarmsight>/../lib/swarmsight,
# so the libraries go to <prefix>/lib (not Debian's multiarch libdir).
include(GNUInstallDirs)
set(SWARMSIGHT_INSTALL_LIBDIR lib)
set(SWARMSIGHT_INSTALL_COMPONENTDIR lib/swarmsight)
set(SWARMSIGHT_INSTALL_CMAKEDIR lib/cmake/swarmsight)

include(cmake/swarmsight.cmake)

if(SWARMSIGHT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(SWARMSIGHT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

if(SWARMSIGHT_WITH_DDS)
  add_subdirectory(idl)
endif()
add_subdirectory(components)
if(SWARMSIGHT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SWARMSIGHT_WITH_DDS)
  add_subdirectory(bridge)
endif()
add_subdirectory(apps)
if(SWARMSIGHT_WITH_DDS)
  if(SWARMSIGHT_BUILD_TESTS)
    add_subdirectory(tests)
  endif()
endif()

# Fuzz harnesses (pure ones always; the message-intake ones need the IDL
# types). With DDS and tests on, tests/CMakeLists.txt picks tests/fuzz up
# with the other test areas.
if((SWARMSIGHT_BUILD_TESTS OR SWARMSIGHT_FUZZ) AND NOT (SWARMSIGHT_WITH_DDS AND SWARMSIGHT_BUILD_TESTS))
  add_subdirectory(tests/fuzz)
endif()

# The single user-facing executable and the benchmark binary collect what the
# subdirectories registered, so they are defined last.
swarmsight_finalize_cli()
if(SWARMSIGHT_BUILD_BENCH)
  swarmsight_finalize_bench()
endif()

# `cmake --install build --prefix P`, the CMake package find_package(swarmsight)
# and the .deb (cpack -G DEB): cmake/install.cmake, docs/sdk.md.
if(SWARMSIGHT_WITH_DDS)
  include(cmake/install.cmake)
endif()
