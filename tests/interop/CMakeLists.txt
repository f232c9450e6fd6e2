# Interoperation with an independent DDS implementation (issue 8): small C
# programs on Cyclone DDS (Debian cyclonedds-dev, C types from our idl/ with
# idlc from cyclonedds-tools) talk to swarmsight over loopback in both directions.
find_package(CycloneDDS QUIET CONFIG)
find_program(CYCLONE_IDLC idlc)
if(NOT CycloneDDS_FOUND OR NOT CYCLONE_IDLC)
  message(STATUS "Cyclone DDS or idlc not found: tests/interop skipped (apt-get install cyclonedds-dev cyclonedds-tools)")
  return()
endif()

# Every IDL the two programs need (with their includes), generated to C.
set(cyclone_idls
  builtin_interfaces/msg/Time std_msgs/msg/Header
  geometry_msgs/msg/Point geometry_msgs/msg/Quaternion geometry_msgs/msg/Pose geometry_msgs/msg/Vector3
  geometry_msgs/msg/PoseWithCovariance geometry_msgs/msg/Twist geometry_msgs/msg/TwistWithCovariance
  nav_msgs/msg/Odometry swarmsight_msgs/msg/DroneState
  std_msgs/msg/ColorRGBA builtin_interfaces/msg/Duration sensor_msgs/msg/CompressedImage
  visualization_msgs/msg/UVCoordinate visualization_msgs/msg/MeshFile visualization_msgs/msg/Marker
  visualization_msgs/msg/MarkerArray
  geometry_msgs/msg/Transform geometry_msgs/msg/TransformStamped tf2_msgs/msg/TFMessage
  px4_msgs/msg/VehicleOdometry px4_msgs/msg/VehicleStatus px4_msgs/msg/TrajectorySetpoint)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/cyclone_gen)
set(cyclone_sources)
foreach(t ${cyclone_idls})
  set(idl ${PROJECT_SOURCE_DIR}/idl/${t}.idl)
  add_custom_command(
    OUTPUT ${gen}/${t}.c ${gen}/${t}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
    # -t: no XTypes type information (matching by type name, as with Fast DDS 2.9);
    # -x final: XCDR1-compatible, the extensibility our fastddsgen types have.
    COMMAND ${CYCLONE_IDLC} -t -x final -Wno-implicit-extensibility -I ${PROJECT_SOURCE_DIR}/idl
            -b ${PROJECT_SOURCE_DIR}/idl -o ${gen} ${idl}
    DEPENDS ${idl}
    COMMENT "idlc ${t}.idl"
    VERBATIM)
  list(APPEND cyclone_sources ${gen}/${t}.c)
endforeach()
add_library(swarmsight_cyclone_types STATIC ${cyclone_sources})
target_include_directories(swarmsight_cyclone_types PUBLIC ${gen})
target_link_libraries(swarmsight_cyclone_types PUBLIC CycloneDDS::ddsc)
target_compile_options(swarmsight_cyclone_types PRIVATE -w)

set(cyclone_bin ${CMAKE_BINARY_DIR}/tests/interop_bin)
foreach(prog cyclone_states_pub cyclone_odometry_sub cyclone_markers_sub cyclone_tf_sub cyclone_px4_agent)
  add_executable(${prog} ${prog}.c)
  target_link_libraries(${prog} PRIVATE swarmsight_cyclone_types m)
  set_target_properties(${prog} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${cyclone_bin})
endforeach()

swarmsight_add_gtest(NAME cyclone_interop_test
  SOURCES cyclone_interop_test.cpp
  LIBS swarmsight_test_support
  LABELS integration
  TIMEOUT 90)
if(TARGET cyclone_interop_test)
  target_compile_definitions(cyclone_interop_test PRIVATE
    CYCLONE_BIN_DIR="${cyclone_bin}" CYCLONE_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/cyclone_loopback.xml")
  add_dependencies(cyclone_interop_test cyclone_states_pub cyclone_odometry_sub cyclone_markers_sub cyclone_tf_sub swarmsight
    swarmsight_component_localization_corrector swarmsight_component_viz_bridge)
endif()

# PX4 through its uXRCE-DDS agent (issue 20): Cyclone plays the agent, px4_bridge answers.
swarmsight_add_gtest(NAME px4_interop_test
  SOURCES px4_interop_test.cpp
  LIBS swarmsight_test_support
  LABELS integration
  TIMEOUT 90)
if(TARGET px4_interop_test)
  target_compile_definitions(px4_interop_test PRIVATE
    CYCLONE_BIN_DIR="${cyclone_bin}" CYCLONE_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/cyclone_loopback.xml")
  add_dependencies(px4_interop_test cyclone_px4_agent swarmsight swarmsight_component_px4_bridge
    swarmsight_component_localization_corrector swarmsight_component_state_publisher)
endif()
