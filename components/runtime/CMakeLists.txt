# Component runtime: filled in by the foundation work (issue 2).
if(NOT SWARMSIGHT_WITH_DDS)
  return()
endif()
