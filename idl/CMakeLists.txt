# The AVP DDS types. C++ is generated at build time by fastddsgen (never
# committed) into the build tree, and compiled without our warning flags.
set(AVP_IDL_FILES avp_types avp_protocol avp_sim)
set(AVP_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)

set(generated)
set(idl_sources)
foreach(name IN LISTS AVP_IDL_FILES)
  list(APPEND idl_sources ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  list(APPEND generated ${AVP_IDL_OUT}/${name}.cxx ${AVP_IDL_OUT}/${name}PubSubTypes.cxx
                        ${AVP_IDL_OUT}/${name}.h ${AVP_IDL_OUT}/${name}PubSubTypes.h)
endforeach()

# One invocation for all files: they include each other.
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${AVP_IDL_OUT}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${AVP_IDL_OUT} -I ${CMAKE_CURRENT_SOURCE_DIR} ${idl_sources}
  DEPENDS ${idl_sources}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "fastddsgen: generating the AVP DDS types"
  VERBATIM)

add_library(avp_idl STATIC ${generated})
add_library(avp::idl ALIAS avp_idl)
target_include_directories(avp_idl SYSTEM PUBLIC ${AVP_IDL_OUT})
target_link_libraries(avp_idl PUBLIC fastcdr fastrtps)
target_compile_options(avp_idl PRIVATE -w)
