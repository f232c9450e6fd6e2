# Message types: one IDL per type in ROS 2 package layout (idl/<pkg>/msg/<Type>.idl),
# generated to C++ at build time with `fastddsgen -typeros2` (never committed), so
# the registered type names are ROS 2's: <pkg>::msg::dds_::<Type>_.
#
# fastddsgen also writes the generated code of every included IDL into the output
# folder; each file is therefore generated into a private scratch folder and only
# its own four files are copied to idl_gen/<pkg>/msg/.
file(GLOB_RECURSE idl_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*/msg/*.idl)
list(SORT idl_files)
set(gen_root ${CMAKE_BINARY_DIR}/idl_gen)
set(all_idl_abs)
foreach(f ${idl_files})
  list(APPEND all_idl_abs ${CMAKE_CURRENT_SOURCE_DIR}/${f})
endforeach()

set(gen_sources)
foreach(f ${idl_files})
  get_filename_component(type ${f} NAME_WE)
  get_filename_component(rel_dir ${f} DIRECTORY)        # <pkg>/msg
  string(REPLACE "/" "_" scratch_name ${rel_dir}_${type})
  set(out_dir ${gen_root}/${rel_dir})
  set(scratch ${CMAKE_BINARY_DIR}/idl_scratch/${scratch_name})
  set(outs ${out_dir}/${type}.h ${out_dir}/${type}.cxx
           ${out_dir}/${type}PubSubTypes.h ${out_dir}/${type}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND sh ${PROJECT_SOURCE_DIR}/cmake/fastddsgen_one.sh ${FASTDDSGEN} ${CMAKE_CURRENT_SOURCE_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${scratch} ${out_dir}
    # Any IDL may include any other; regenerate when one changes (cheap, rare).
    DEPENDS ${all_idl_abs} ${PROJECT_SOURCE_DIR}/cmake/fastddsgen_one.sh
    COMMENT "fastddsgen ${f}"
    VERBATIM)
  list(APPEND gen_sources ${out_dir}/${type}.cxx ${out_dir}/${type}PubSubTypes.cxx)
endforeach()

# One shared library: the container and every component .so must share a single
# copy of the type support.
add_library(swarmsight_msgs SHARED ${gen_sources})
target_include_directories(swarmsight_msgs PUBLIC ${gen_root})
target_link_libraries(swarmsight_msgs PUBLIC fastrtps fastcdr)
# Generated code is not ours to warn about.
target_compile_options(swarmsight_msgs PRIVATE -w)
set_property(GLOBAL PROPERTY SWARMSIGHT_IDL_FILES "${idl_files}")
