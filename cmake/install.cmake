# What `cmake --install build --prefix P` installs (and so what the .deb holds):
#
#   P/bin/swarmsight                      the one executable
#   P/lib/libswarmsight_runtime.so        component API + container (swarmsight::runtime)
#   P/lib/libswarmsight_msgs.so           generated message types (swarmsight::msgs)
#   P/lib/libswarmsight_common.a          parameters, angles, chi² (swarmsight::common)
#   P/lib/swarmsight/libswarmsight_*.so   the components, loaded by name
#   P/include/swarmsight/...              public headers; generated ones in include/swarmsight/gen
#   P/share/swarmsight/idl, /msg, /config IDL files, ROS 2 .msg package, config examples
#   P/lib/cmake/swarmsight/               find_package(swarmsight): targets + swarmsight_add_component()
#   P/lib/systemd/system/swarmsight-container@.service
#
# Out-of-tree components: examples/out_of_tree_component, docs/sdk.md.
include(CMakePackageConfigHelpers)

install(TARGETS swarmsight_runtime swarmsight_msgs swarmsight_common
  EXPORT swarmsightTargets
  LIBRARY DESTINATION ${SWARMSIGHT_INSTALL_LIBDIR} COMPONENT runtime
  ARCHIVE DESTINATION ${SWARMSIGHT_INSTALL_LIBDIR} COMPONENT dev)

# Public headers of the component API and of common; generated message headers.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/components/runtime/include/ ${PROJECT_SOURCE_DIR}/components/common/include/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY ${SWARMSIGHT_IDL_GEN_DIR}/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/swarmsight/gen COMPONENT dev FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")

install(DIRECTORY ${PROJECT_SOURCE_DIR}/idl/ DESTINATION ${CMAKE_INSTALL_DATADIR}/swarmsight/idl COMPONENT dev
  FILES_MATCHING PATTERN "*.idl")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/bridge/ros2/swarmsight_msgs/
  DESTINATION ${CMAKE_INSTALL_DATADIR}/swarmsight/ros2/swarmsight_msgs COMPONENT dev)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/containers ${PROJECT_SOURCE_DIR}/config/scenarios
  DESTINATION ${CMAKE_INSTALL_DATADIR}/swarmsight/config COMPONENT runtime)
# The shipped learned drone detector (backend: yolo) and its model card.
install(FILES ${PROJECT_SOURCE_DIR}/models/drone_yolo.onnx ${PROJECT_SOURCE_DIR}/models/drone_yolo.md
  DESTINATION ${CMAKE_INSTALL_DATADIR}/swarmsight/models COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/config/systemd/swarmsight-container@.service
  DESTINATION lib/systemd/system COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/config/systemd/drone.env.example
  DESTINATION ${CMAKE_INSTALL_DATADIR}/swarmsight/config/systemd COMPONENT runtime)

install(EXPORT swarmsightTargets NAMESPACE swarmsight:: DESTINATION ${SWARMSIGHT_INSTALL_CMAKEDIR} COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/swarmsightConfig.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/swarmsightConfig.cmake
  INSTALL_DESTINATION ${SWARMSIGHT_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/swarmsightConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/swarmsightConfig.cmake ${CMAKE_BINARY_DIR}/cmake/swarmsightConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/swarmsightComponent.cmake
  DESTINATION ${SWARMSIGHT_INSTALL_CMAKEDIR} COMPONENT dev)

# The .deb: `cpack -G DEB` in the build folder (docs/sdk.md). One package with
# the executable, components, headers and CMake package; its Depends come from
# the Debian libraries the binaries link (dpkg-shlibdeps). Build with
# -DSWARMSIGHT_NATIVE=OFF for a package that runs on other CPUs.
set(CPACK_PACKAGE_NAME swarmsight)
set(CPACK_PACKAGE_VENDOR "swarmsight")
set(CPACK_PACKAGE_CONTACT "swarmsight maintainers <maintainers@swarmsight.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Drone swarm relative localization by active mutual observation (Fast DDS components)")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# libswarmsight_runtime/msgs are ours, in the package itself.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${CMAKE_BINARY_DIR}/lib)
# Headers need the -dev packages of what the public headers include.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libfastrtps-dev, libfastcdr-dev, libyaml-cpp-dev, libspdlog-dev, libeigen3-dev")
set(CPACK_GENERATOR DEB)
include(CPack)
