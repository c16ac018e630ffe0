add_library(hilnet_plant STATIC
  bearing_plant.cc
  bearing_config.cc
  plant_model.cc
  stepper_plant.cc
  stepper_config.cc
  stage_plant.cc
  stage_config.cc
  plant_session.cc
  server_loop.cc
  sample_log.cc
  plant_report.cc
  linearize.cc)
add_library(hilnet::plant ALIAS hilnet_plant)
target_include_directories(hilnet_plant PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(hilnet_plant PUBLIC hilnet::sensors hilnet::common Eigen3::Eigen)
target_compile_features(hilnet_plant PUBLIC cxx_std_20)
target_compile_options(hilnet_plant PRIVATE -Wall -Wextra)

add_executable(plant_server main.cc)
target_link_libraries(plant_server PRIVATE hilnet::plant hilnet::run CLI11::CLI11)
set_target_properties(plant_server PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
