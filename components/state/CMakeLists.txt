if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_component(NAME state_publisher SOURCES state_publisher_component.cpp)
