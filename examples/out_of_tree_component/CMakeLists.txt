# A component of your own, built against an installed swarmsight:
#   cmake -S examples/out_of_tree_component -B build-example -DCMAKE_PREFIX_PATH=<swarmsight prefix>
#   cmake --build build-example
#   SWARMSIGHT_COMPONENT_PATH=build-example swarmsight container --drone-id 7 \
#     --config examples/out_of_tree_component/beacon.yaml --duration 5
cmake_minimum_required(VERSION 3.24)
project(swarmsight_beacon_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(swarmsight 0.1 REQUIRED)

# libswarmsight_beacon.so, loaded as `component: beacon`.
swarmsight_add_component(NAME beacon SOURCES beacon_component.cpp)
