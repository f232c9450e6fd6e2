# Applications: the `swarmsight` executable's subcommands, one folder per
# subcommand group (apps/main holds main() and the registry). Every
# apps/<group>/CMakeLists.txt is picked up automatically.
add_subdirectory(main)
file(GLOB groups RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT groups)
foreach(g ${groups})
  get_filename_component(dir ${g} DIRECTORY)
  if(NOT dir STREQUAL "main")
    add_subdirectory(${dir})
  endif()
endforeach()
