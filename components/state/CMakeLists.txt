# State (namespace swarmsight::state): the state_publisher component (VIO ->
# /swarm/states at a bounded rate), parameters in include/.
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_component(NAME state_publisher SOURCES state_publisher_component.cpp)
target_include_directories(swarmsight_component_state_publisher PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
