# furrow_generate_idl(<target> [ROS2] IDL_FILES <files...>)
# Runs fastddsgen on each IDL file at build time into ${CMAKE_CURRENT_BINARY_DIR}/idl/ and
# builds the generated type support into a static library <target> (linked with fastcdr and
# fastrtps). ROS2 adds -typeros2 (ROS 2 type names, e.g. geometry_msgs::msg::dds_::Twist_).
# fastddsgen fails unless its output folder exists, so the command creates it first.
function(furrow_generate_idl target)
  cmake_parse_arguments(ARG "ROS2" "" "IDL_FILES" ${ARGN})
  set(flags -replace -cs)
  if(ARG_ROS2)
    list(APPEND flags -typeros2)
  endif()
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/idl)
  set(sources)
  foreach(idl ${ARG_IDL_FILES})
    get_filename_component(name ${idl} NAME_WE)
    set(generated ${out_dir}/${name}.cxx ${out_dir}/${name}PubSubTypes.cxx
                  ${out_dir}/${name}.h ${out_dir}/${name}PubSubTypes.h)
    add_custom_command(
      OUTPUT ${generated}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
      COMMAND fastddsgen ${flags} -d ${out_dir} ${idl}
      DEPENDS ${idl}
      COMMENT "fastddsgen ${name}.idl"
      VERBATIM)
    list(APPEND sources ${out_dir}/${name}.cxx ${out_dir}/${name}PubSubTypes.cxx)
  endforeach()
  add_library(${target} STATIC ${sources})
  target_include_directories(${target} PUBLIC ${out_dir})
  # Generated code is not ours to fix: no -Werror, no pedantic warnings.
  target_compile_options(${target} PRIVATE -w)
  target_link_libraries(${target} PUBLIC fastcdr fastrtps)
endfunction()
