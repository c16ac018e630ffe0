# hilnet::analysis: what a run's samples say: step metrics and percentiles,
# the samples table (CSV, MAT), the swap audit, the bearing's loop model, the
# stepper's and the stage's figures of merit.
add_library(hilnet_analysis STATIC
  run_metrics.cc
  mat_file.cc
  samples_table.cc
  swap_audit.cc
  bearing_loop_model.cc
  stepper_report.cc
  stage_report.cc
  stall_attribution.cc)
add_library(hilnet::analysis ALIAS hilnet_analysis)
target_include_directories(hilnet_analysis PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(hilnet_analysis PUBLIC hilnet::run PRIVATE PkgConfig::MATIO)
target_compile_features(hilnet_analysis PUBLIC cxx_std_20)
target_compile_options(hilnet_analysis PRIVATE -Wall -Wextra)
