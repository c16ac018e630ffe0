find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per area, registered by this helper (fmt's idiom).
function(hilnet_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_compile_definitions(${name} PRIVATE
    HILNET_BIN_DIR="${PROJECT_BINARY_DIR}/bin" HILNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Tests that start processes and measure time run alone, so timings are not
  # skewed by whatever else ctest -j runs.
  set(serial FALSE)
  if("integration" IN_LIST T_LABELS)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" RUN_SERIAL ${serial} DISCOVERY_TIMEOUT 30)
endfunction()

if(HILNET_TESTS)
  # Unit tests mirror the folders; each links only the library it tests.
  hilnet_test(layering_test SOURCES unit/layering_test.cc LABELS unit)
  hilnet_test(untrusted_text_test SOURCES unit/common/untrusted_text_test.cc LIBS hilnet::common LABELS unit)
  hilnet_test(sensors_test SOURCES unit/sensors/converters_test.cc LIBS hilnet::sensors LABELS unit)
  hilnet_test(controller_test SOURCES unit/controller_client/c2d_frequency_test.cc unit/controller_client/control_board_test.cc
              unit/controller_client/estimators_test.cc unit/controller_client/lead_lag_test.cc unit/controller_client/riccati_lqr_test.cc
              unit/controller_client/role_machine_test.cc
              LIBS hilnet::controller LABELS unit)
  # The loop against a scripted endpoint: a real bearing law needs the plant's descriptor.
  hilnet_test(client_loop_test SOURCES unit/controller_client/client_loop_test.cc
              LIBS hilnet::controller hilnet::plant hilnet::transport LABELS unit)
  hilnet_test(control_agent_test SOURCES unit/controller_client/control_agent_test.cc
              LIBS hilnet::controller hilnet::plant hilnet::transport LABELS unit)
  hilnet_test(plant_test SOURCES unit/plant_server/plant_session_test.cc LIBS hilnet::plant LABELS unit)
  # The documents' designs against the emulated plants: both libraries.
  hilnet_test(design_test SOURCES unit/design/thesis_design_test.cc unit/design/stepper_model_test.cc unit/design/stepper_test.cc
              unit/design/stage_test.cc unit/design/command_fuzz_test.cc unit/design/fit_check_test.cc
              LIBS hilnet::controller hilnet::plant LABELS unit)
  hilnet_test(run_test SOURCES unit/run/scenario_config_test.cc unit/run/governance_test.cc LIBS hilnet::run LABELS unit)
  # The systemd units, offline (systemd-analyze verify and security).
  add_test(NAME Deploy.TheSystemdUnitsVerifyAndRunSandboxedAsTheirOwnUser
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/deploy/systemd_units_test.sh" "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}/bin")
  set_tests_properties(Deploy.TheSystemdUnitsVerifyAndRunSandboxedAsTheirOwnUser PROPERTIES LABELS unit)
  # Its own executable: it replaces malloc for the whole process.
  hilnet_test(no_allocation_test SOURCES unit/run/no_allocation_test.cc LIBS hilnet::run LABELS unit)
  hilnet_test(analysis_test SOURCES unit/analysis/samples_mat_test.cc unit/analysis/swap_audit_test.cc unit/analysis/metrics_test.cc
              unit/analysis/link_emulation_test.cc unit/analysis/mass_robustness_test.cc unit/analysis/stall_attribution_test.cc
              LIBS hilnet::analysis PkgConfig::MATIO LABELS unit)
  hilnet_test(cli_test SOURCES unit/cli/budget_test.cc unit/cli/lockstep_latency_test.cc unit/cli/model_command_test.cc
              unit/cli/operating_points_test.cc unit/cli/report_sweep_test.cc unit/cli/study_test.cc unit/cli/can_layout_test.cc
              unit/cli/watch_text_test.cc unit/cli/scope_http_limits_test.cc
              LIBS hilnet::orchestrator LABELS unit)
  hilnet_test(bearing_loop_test SOURCES integration/bearing_loop_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  hilnet_test(stepper_loop_test SOURCES integration/stepper_loop_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  hilnet_test(stage_loop_test SOURCES integration/stage_loop_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  hilnet_test(swap_loop_test SOURCES integration/swap_loop_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  hilnet_test(sweep_array_test SOURCES integration/sweep_array_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  hilnet_test(mixed_vendor_test SOURCES integration/mixed_vendor_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  hilnet_test(cyclone_shared_memory_test SOURCES integration/cyclone_shared_memory_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  hilnet_test(controller_death_test SOURCES integration/controller_death_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  hilnet_test(stall_detector_test SOURCES integration/stall_detector_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  hilnet_test(watch_test SOURCES integration/watch_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  # The live scope in a real browser (Debian's chromium, headless): a click on
  # the page hands the bearing over; the screenshot is kept.
  add_test(NAME Scope.AClickOnThePageHandsTheBearingToTheSlidingController
           COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/scope/scope_test.py" "${PROJECT_BINARY_DIR}/bin"
                   "${PROJECT_SOURCE_DIR}/deploy/scenarios" "${PROJECT_BINARY_DIR}/test_artefacts/scope")
  # RUN_SERIAL: a browser beside another real-time test would be that test's noise.
  set_tests_properties(Scope.AClickOnThePageHandsTheBearingToTheSlidingController PROPERTIES
                       LABELS integration TIMEOUT 300 RUN_SERIAL TRUE)
  hilnet_test(loop_transmission_test SOURCES integration/loop_transmission_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  hilnet_test(can_vm_test SOURCES integration/can_vm_test.cc
              LIBS nlohmann_json::nlohmann_json hilnet::socketcan LABELS integration)
  hilnet_test(netns_test SOURCES integration/netns_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  hilnet_test(golden_samples_test SOURCES integration/golden_samples_test.cc
              LIBS nlohmann_json::nlohmann_json OpenSSL::Crypto LABELS integration)
  add_dependencies(golden_samples_test hilnet_cli plant_server controller_client)
  hilnet_test(extending_test SOURCES integration/extending_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  add_dependencies(extending_test hilnet_cli plant_server controller_client)
  # An attacker's participant for the security tests (tests/security/intruder.cc).
  add_executable(hilnet_intruder security/intruder.cc)
  target_link_libraries(hilnet_intruder PRIVATE hilnet::transport hilnet::wire CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_include_directories(hilnet_intruder PRIVATE "${PROJECT_SOURCE_DIR}")
  target_compile_definitions(hilnet_intruder PRIVATE
    HILNET_DEFAULT_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback_profile.xml")
  set_target_properties(hilnet_intruder PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
  # An attacker on the path with raw RTPS and no DDS at all (tests/security/rtps_forger.cc).
  add_executable(hilnet_rtps_forger security/rtps_forger.cc)
  set_target_properties(hilnet_rtps_forger PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
  hilnet_test(security_test SOURCES integration/security_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  add_dependencies(security_test hilnet_cli plant_server controller_client hilnet_intruder hilnet_rtps_forger)

  # The no-allocation test of the real-time loops: an allocation probe
  # preloaded into the run's processes, and a plugin law that allocates, for
  # its counterparts (tests/probes/).
  add_library(hilnet_alloc_probe MODULE probes/alloc_probe.cc)
  target_compile_features(hilnet_alloc_probe PRIVATE cxx_std_20)
  add_library(hilnet_allocating_law MODULE probes/allocating_law.cc)
  target_include_directories(hilnet_allocating_law PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(hilnet_allocating_law PRIVATE hilnet_plugin_support)
  set_target_properties(hilnet_alloc_probe hilnet_allocating_law PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
  hilnet_test(no_allocation_loop_test SOURCES integration/no_allocation_loop_test.cc
              LIBS nlohmann_json::nlohmann_json LABELS integration)
  target_compile_definitions(no_allocation_loop_test PRIVATE HILNET_LIB_DIR="${PROJECT_BINARY_DIR}/lib")
  target_compile_definitions(controller_death_test PRIVATE HILNET_LIB_DIR="${PROJECT_BINARY_DIR}/lib")
  target_compile_definitions(security_test PRIVATE HILNET_LIB_DIR="${PROJECT_BINARY_DIR}/lib")
  add_dependencies(security_test hilnet_allocating_law)
  add_dependencies(controller_death_test hilnet_cli plant_server controller_client hilnet_allocating_law)
  add_dependencies(no_allocation_loop_test hilnet_cli plant_server controller_client hilnet_alloc_probe hilnet_allocating_law)

  # The integration tests need the processes they start.
  add_dependencies(bearing_loop_test hilnet_cli plant_server controller_client dds_pingpong)
  add_dependencies(stepper_loop_test hilnet_cli plant_server controller_client)
  add_dependencies(stage_loop_test hilnet_cli plant_server controller_client)
  add_dependencies(swap_loop_test hilnet_cli plant_server controller_client)
  add_dependencies(watch_test hilnet_cli plant_server controller_client)
  add_dependencies(netns_test hilnet_cli plant_server controller_client)
  add_dependencies(loop_transmission_test hilnet_cli plant_server controller_client)
  add_dependencies(can_vm_test hilnet_cli plant_server controller_client)
endif()

if(HILNET_BENCH)
  add_subdirectory(bench)
endif()
