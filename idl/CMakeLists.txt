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

# Cyclone DDS's idlc makes C types of the same IDL; transport/cyclonedds links them.
find_package(CycloneDDS REQUIRED)
find_program(IDLC idlc REQUIRED)
set(cyclone_gen_root "${CMAKE_CURRENT_BINARY_DIR}/generated_cyclonedds")
set(cyclone_gen_dir "${cyclone_gen_root}/cyclonedds")
set(cyclone_sources "${cyclone_gen_dir}/hilnet_types.c" "${cyclone_gen_dir}/hilnet_types.h")
add_custom_command(
  OUTPUT ${cyclone_sources}
  COMMAND ${CMAKE_COMMAND} -E make_directory "${cyclone_gen_dir}"
  COMMAND ${IDLC} -o "${cyclone_gen_dir}" "${CMAKE_CURRENT_SOURCE_DIR}/hilnet_types.idl"
  DEPENDS hilnet_types.idl
  COMMENT "idlc hilnet_types.idl")
add_library(hilnet_wire_cyclonedds STATIC ${cyclone_sources})
add_library(hilnet::wire_cyclonedds ALIAS hilnet_wire_cyclonedds)
target_include_directories(hilnet_wire_cyclonedds PUBLIC "${cyclone_gen_root}")
target_link_libraries(hilnet_wire_cyclonedds PUBLIC CycloneDDS::ddsc)
set_target_properties(hilnet_wire_cyclonedds PROPERTIES POSITION_INDEPENDENT_CODE ON)
