# Known map (OctoMap) of one drone: pure library, no DDS.
swarmsight_add_library(NAME swarmsight_known_map
  SOURCES src/known_map.cpp src/cloud_decode.cpp
  LIBS swarmsight_common octomap octomath opencv_core Eigen3::Eigen)

swarmsight_add_gtest(NAME known_map_test
  SOURCES test/known_map_test.cpp test/cloud_decode_test.cpp
  LIBS swarmsight_known_map)

if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_component(NAME local_mapper SOURCES local_mapper_component.cpp LIBS swarmsight_known_map)
