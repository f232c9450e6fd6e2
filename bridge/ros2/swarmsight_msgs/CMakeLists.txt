# A ROS 2 (ament) package, built in a ROS 2 workspace with colcon, NOT part of
# swarmsight's own build: copy or symlink this folder into <ws>/src and run
# `colcon build --packages-select swarmsight_msgs`.
cmake_minimum_required(VERSION 3.8)
project(swarmsight_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

file(GLOB msg_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} msg/*.msg)
rosidl_generate_interfaces(${PROJECT_NAME}
  ${msg_files}
  DEPENDENCIES std_msgs geometry_msgs builtin_interfaces)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
