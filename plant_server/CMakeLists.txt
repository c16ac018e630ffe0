add_library(hilnet_plant STATIC
  bearing_plant.cc
  bearing_config.cc
  plant_model.cc
  stepper_plant.cc
  stepper_config.cc
  stage_plant.cc
  stage_config.cc
  plant_session.cc
  telemetry.cc
  server_loop.cc
  sample_log.cc
  plant_report.cc
  plugin_plant.cc
  linearize.cc)
add_library(hilnet::plant ALIAS hilnet_plant)
target_include_directories(hilnet_plant PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(hilnet_plant PUBLIC hilnet::sensors hilnet::common Eigen3::Eigen)
target_compile_features(hilnet_plant PUBLIC cxx_std_20)
target_compile_options(hilnet_plant PRIVATE -Wall -Wextra)

# PlantModel's default integrate() for plant plugins (cmake/install.cmake):
# position-independent, so a plugin's shared library can link it in.
add_library(hilnet_plant_plugin_support STATIC plant_model.cc)
set_target_properties(hilnet_plant_plugin_support PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(hilnet_plant_plugin_support PRIVATE "${PROJECT_SOURCE_DIR}")
target_link_libraries(hilnet_plant_plugin_support PUBLIC hilnet_plugin_support)

add_executable(plant_server main.cc)
target_link_libraries(plant_server PRIVATE hilnet::plant hilnet::run CLI11::CLI11)
set_target_properties(plant_server PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
