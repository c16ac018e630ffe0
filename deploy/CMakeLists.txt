# The CLI: its commands, process supervision and the reports (the product
# itself is in run/, analysis/ and below).
include("${PROJECT_SOURCE_DIR}/cmake/scope_assets.cmake")
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(hilnet_orchestrator STATIC
  cli/process_runner.cc
  cli/private_run_dir.cc
  cli/scope_command.cc
  cli/scope_http_limits.cc
  "${HILNET_SCOPE_ASSETS_CC}"
  cli/iceoryx_broker.cc
  cli/plots.cc
  cli/run_report.cc
  cli/key_figures.cc
  cli/host_placement.cc
  cli/netns_test.cc
  cli/scale_command.cc
  cli/run_progress.cc
  cli/run_command.cc
  cli/stall_detector.cc
  cli/thread_table.cc
  cli/model_command.cc
  cli/study_command.cc
  cli/swap_study.cc
  cli/failover_study.cc
  cli/fidelity_study.cc
  cli/control_command.cc
  cli/control_on_bus.cc
  cli/echo_command.cc
  cli/bode_command.cc
  cli/sweep_command.cc
  cli/sweep_array.cc
  cli/margin_command.cc
  cli/budget_command.cc
  cli/report_command.cc
  cli/can_tools.cc)
add_library(hilnet::orchestrator ALIAS hilnet_orchestrator)
target_link_libraries(hilnet_orchestrator PUBLIC hilnet::run hilnet::analysis PRIVATE PkgConfig::HTTPLIB)
target_compile_options(hilnet_orchestrator PRIVATE -Wall -Wextra)

add_executable(hilnet_cli cli/main.cc)
target_link_libraries(hilnet_cli PRIVATE hilnet::orchestrator CLI11::CLI11)
target_compile_definitions(hilnet_cli PRIVATE HILNET_VERSION="${PROJECT_VERSION}")
set_target_properties(hilnet_cli PROPERTIES OUTPUT_NAME hilnet RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
