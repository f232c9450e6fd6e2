# `swarmsight container` (one drone's container), `swarmsight swarm` (N
# containers on this host) and `swarmsight clean-shm`.
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_command(NAME container SOURCES container_command.cpp LIBS swarmsight_runtime)
swarmsight_add_command(NAME swarm SOURCES swarm_command.cpp LIBS swarmsight_runtime)
swarmsight_add_command(NAME clean_shm SOURCES clean_shm_command.cpp LIBS swarmsight_runtime)
