# swarmsight_add_component(NAME <name> SOURCES ... [LIBS ...] [INSTALL])
#
# For components built outside the swarmsight tree against an installed
# swarmsight (find_package(swarmsight)): builds libswarmsight_<name>.so, a
# MODULE library the container loads by the name <name> (the sources use
# SWARMSIGHT_REGISTER_COMPONENT(Class, "<name>")). Point the container at it
# with SWARMSIGHT_COMPONENT_PATH=<build dir>, or give INSTALL to install it
# next to swarmsight's own components (<swarmsight prefix>/lib/swarmsight).
function(swarmsight_add_component)
  cmake_parse_arguments(A "INSTALL" "NAME" "SOURCES;LIBS" ${ARGN})
  if(NOT A_NAME OR NOT A_SOURCES)
    message(FATAL_ERROR "swarmsight_add_component: NAME and SOURCES are required")
  endif()
  set(target swarmsight_component_${A_NAME})
  add_library(${target} MODULE ${A_SOURCES})
  target_link_libraries(${target} PRIVATE swarmsight::runtime ${A_LIBS})
  target_compile_features(${target} PRIVATE cxx_std_17)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME swarmsight_${A_NAME} PREFIX "lib"
    POSITION_INDEPENDENT_CODE ON)
  if(A_INSTALL)
    install(TARGETS ${target} LIBRARY DESTINATION "${swarmsight_COMPONENT_INSTALL_DIR}")
  endif()
endfunction()
