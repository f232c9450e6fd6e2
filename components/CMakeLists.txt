# common and runtime first; every other folder with a CMakeLists.txt is a
# component (or pure library) and is picked up automatically.
add_subdirectory(common)
add_subdirectory(runtime)
file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT children)
foreach(child ${children})
  get_filename_component(dir ${child} DIRECTORY)
  if(NOT dir STREQUAL "common" AND NOT dir STREQUAL "runtime")
    add_subdirectory(${dir})
  endif()
endforeach()
