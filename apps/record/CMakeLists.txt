# `swarmsight record` and `swarmsight bag info|replay` (docs/recording.md); the
# bag format, recorder and replay are libraries in bridge/record.
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
swarmsight_add_command(NAME record SOURCES record_command.cpp LIBS swarmsight_recorder)
swarmsight_add_command(NAME bag SOURCES bag_command.cpp LIBS swarmsight_recorder)
