add_library(hilnet_controller STATIC
  c2d.cc
  riccati.cc
  lqr.cc
  frequency.cc
  estimators.cc
  lead_lag.cc
  bearing_control.cc
  mimo_lead_lag.cc
  lqg_control.cc
  stepper_model.cc
  stage_control.cc
  feedback_linearization.cc
  sliding_control.cc
  controller_core.cc
  controller_config.cc
  law_registry.cc
  user_law_adapter.cc
  plugin_law.cc
  role_machine.cc
  python_law.cc
  client_loop.cc
  control_agent.cc)
add_library(hilnet::controller ALIAS hilnet_controller)
target_include_directories(hilnet_controller PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(hilnet_controller PUBLIC hilnet::common Eigen3::Eigen PRIVATE pybind11::embed ${CMAKE_DL_LIBS})
target_compile_features(hilnet_controller PUBLIC cxx_std_20)
target_compile_options(hilnet_controller PRIVATE -Wall -Wextra)

add_executable(controller_client main.cc)
target_link_libraries(controller_client PRIVATE hilnet::controller hilnet::run CLI11::CLI11)
set_target_properties(controller_client PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
