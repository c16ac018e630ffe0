add_executable(dds_pingpong dds_pingpong.cc)
target_link_libraries(dds_pingpong PRIVATE hilnet::wire hilnet::common)
target_compile_definitions(dds_pingpong PRIVATE
  HILNET_DEFAULT_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback_profile.xml")
set_target_properties(dds_pingpong PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")

find_package(benchmark REQUIRED)
add_executable(plant_controller_bench plant_controller_bench.cc)
target_link_libraries(plant_controller_bench PRIVATE hilnet::orchestrator benchmark::benchmark)
target_compile_definitions(plant_controller_bench PRIVATE HILNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(plant_controller_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")

add_executable(transport_pingpong transport_pingpong.cc)
target_link_libraries(transport_pingpong PRIVATE hilnet::orchestrator hilnet::transport hilnet::common)
set_target_properties(transport_pingpong PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
