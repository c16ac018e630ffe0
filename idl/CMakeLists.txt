# fastddsgen runs at build time into the build tree; only transport/ links this.
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(gen_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
set(gen_sources
  "${gen_dir}/hilnet_types.cxx" "${gen_dir}/hilnet_types.h"
  "${gen_dir}/hilnet_typesPubSubTypes.cxx" "${gen_dir}/hilnet_typesPubSubTypes.h")
add_custom_command(
  OUTPUT ${gen_sources}
  COMMAND ${CMAKE_COMMAND} -E make_directory "${gen_dir}"
  COMMAND ${FASTDDSGEN} -replace -d "${gen_dir}" "${CMAKE_CURRENT_SOURCE_DIR}/hilnet_types.idl"
  DEPENDS hilnet_types.idl
  COMMENT "fastddsgen hilnet_types.idl")
add_library(hilnet_wire STATIC ${gen_sources})
add_library(hilnet::wire ALIAS hilnet_wire)
target_include_directories(hilnet_wire PUBLIC "${gen_dir}")
target_link_libraries(hilnet_wire PUBLIC fastcdr fastrtps)
target_compile_features(hilnet_wire PUBLIC cxx_std_20)
set_target_properties(hilnet_wire PROPERTIES POSITION_INDEPENDENT_CODE ON)
