# ROS 2 bridge (issue 8): every bridge/<part>/CMakeLists.txt (viz, recorder, ...)
# is picked up automatically.
file(GLOB parts RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT parts)
foreach(part ${parts})
  get_filename_component(dir ${part} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
