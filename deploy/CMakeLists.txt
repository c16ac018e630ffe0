# The orchestrator: scenario validation (shared with the processes it starts),
# process supervision and reporting.
add_library(hilnet_scenario STATIC cli/scenario.cc cli/dds_profile.cc)
add_library(hilnet::scenario ALIAS hilnet_scenario)
target_include_directories(hilnet_scenario PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(hilnet_scenario PUBLIC hilnet::plant hilnet::controller hilnet::common)
target_compile_definitions(hilnet_scenario PRIVATE HILNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_features(hilnet_scenario PUBLIC cxx_std_20)

add_library(hilnet_orchestrator STATIC
  cli/process_runner.cc
  cli/inprocess_run.cc
  cli/samples_table.cc
  cli/plots.cc
  cli/stepper_report.cc
  cli/stage_report.cc
  cli/run_report.cc
  cli/swap_audit.cc
  cli/host_placement.cc
  cli/netns_test.cc
  cli/scale_command.cc
  cli/run_command.cc
  cli/model_command.cc
  cli/study_command.cc
  cli/swap_study.cc
  cli/failover_study.cc
  cli/control_command.cc
  cli/bearing_loop_model.cc
  cli/bode_command.cc
  cli/sweep_command.cc
  cli/margin_command.cc
  cli/budget_command.cc
  cli/report_command.cc
  cli/can_tools.cc)
add_library(hilnet::orchestrator ALIAS hilnet_orchestrator)
target_link_libraries(hilnet_orchestrator PUBLIC hilnet::scenario hilnet::socketcan PRIVATE PkgConfig::MATIO hilnet::transport)
target_compile_options(hilnet_orchestrator PRIVATE -Wall -Wextra)

add_executable(hilnet_cli cli/main.cc)
target_link_libraries(hilnet_cli PRIVATE hilnet::orchestrator CLI11::CLI11)
set_target_properties(hilnet_cli PROPERTIES OUTPUT_NAME hilnet RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
