// hilnet: the orchestrator CLI.
#include "common/config_node.h"
#include "deploy/cli/bode_command.h"
#include "deploy/cli/budget_command.h"
#include "deploy/cli/can_tools.h"
#include "deploy/cli/control_command.h"
#include "deploy/cli/control_on_bus.h"
#include "deploy/cli/echo_command.h"
#include "deploy/cli/margin_command.h"
#include "deploy/cli/model_command.h"
#include "deploy/cli/netns_test.h"
#include "deploy/cli/report_command.h"
#include "deploy/cli/run_command.h"
#include "deploy/cli/run_progress.h"
#include "deploy/cli/scale_command.h"
#include "deploy/cli/scope_command.h"
#include "deploy/cli/study_command.h"
#include "deploy/cli/sweep_array.h"
#include "deploy/cli/sweep_command.h"
#include "run/scenario.h"
#include "transport/cyclonedds/cyclonedds_transport.h"
#include "transport/fastdds/dds_profile.h"

#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>

namespace {

constexpr const char* kVendorHelp =
    "the run's DDS vendor: fastdds | cyclonedds (default: a secured run's, cyclonedds, else fastdds)";

// --transport as named, or the vendor a scenario gets when it names none.
hilnet::TransportKind vendor(const std::string& named, bool secured) {
  if (named.empty()) return hilnet::default_transport(secured);
  return named == "cyclonedds" ? hilnet::TransportKind::kCycloneDds : hilnet::TransportKind::kFastDds;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hilnet: hardware-in-the-loop emulation for precision motion control"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hilnet " HILNET_VERSION);
  // The wrapper's own commands, so that one help names every command.
  app.footer(
      "The ./hilnet wrapper adds: build, demo, test, bench, soak, netns-test, can-vm and install (./hilnet help).\n"
      "Topics and their types: docs/architecture.md, \"Topics\".");

  hilnet::RunOptions run;
  CLI::App* run_cmd = app.add_subcommand("run", "run a scenario and write its report");
  run_cmd->add_option("scenario", run.scenario_path, "scenario YAML file")->required();
  run_cmd->add_option("--set", run.overrides, "override a scenario key: key=value (repeatable)");
  run_cmd->add_option("--out", run.out_dir, "run directory")->required();
  run_cmd->add_flag("--quiet", run.quiet, "print only the summary path");
  std::string run_outputs = "all";
  run_cmd->add_option("--outputs", run_outputs, "summary (summary.json only) | csv (and samples.csv) | all (and samples.mat, plots)")
      ->check(CLI::IsMember({"summary", "csv", "all"}));

  run_cmd->add_option("--scope", run.scope, "serve a live scope of the run at [ADDR:]PORT (default address 127.0.0.1)");

  hilnet::ScopeOptions scope;
  std::string scope_listen = "127.0.0.1:8080", scope_transport;
  CLI::App* scope_cmd = app.add_subcommand("scope", "watch and steer a running loop in the browser (a local web page)");
  scope_cmd->add_option("plant", scope.plant, "the plant's instance name (e.g. bearing)")->required();
  scope_cmd->add_option("--domain", scope.domain, "DDS domain of the run (hilnet run prints it)")->required();
  scope_cmd->add_option("--listen", scope_listen, "[ADDR:]PORT to serve the page at (default 127.0.0.1:8080)");
  scope_cmd->add_option("--transport", scope_transport, kVendorHelp)
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  scope_cmd->add_option("--security-dir", scope.security_dir, "a secured run's security directory (RUN/security)");
  scope_cmd->add_option("--identity", scope.identity, "with --security-dir: operator (steers) or monitor (watches)");
  std::string scope_token_file;
  scope_cmd->add_option("--token-file", scope_token_file,
                        "the file holding the steering token to use (default: a fresh one, in a new private file whose path is printed)");

  hilnet::EchoOptions echo;
  std::string echo_topic, echo_transport;
  CLI::App* echo_cmd = app.add_subcommand("echo", "print a running plant's samples of one topic, decoded (like ros2 topic echo)");
  echo_cmd->add_option("topic", echo_topic,
                       "measurement | command | descriptor | status | controller_status | control_request | telemetry, "
                       "or hilnet/INSTANCE/one of them")
      ->required();
  echo_cmd->add_option("--domain", echo.domain, "DDS domain of the run (hilnet run prints it)")->required();
  echo_cmd->add_option("--instance", echo.plant, "the plant's instance name (default bearing)");
  echo_cmd->add_option("--count", echo.count, "stop after this many samples (default: until Ctrl-C)")->check(CLI::NonNegativeNumber);
  echo_cmd->add_option("--idle-exit", echo.idle_exit_s, "stop after this many seconds without a sample (default 5, 0: never)")
      ->check(CLI::Range(0.0, 86400.0));
  echo_cmd->add_option("--transport", echo_transport, kVendorHelp)
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  echo_cmd->add_option("--security-dir", echo.security_dir, "a secured run's security directory (RUN/security)");
  echo_cmd->add_option("--identity", echo.identity, "with --security-dir: the identity to read as (default monitor)");

  std::string check_path;
  std::vector<std::string> check_sets;
  CLI::App* check_cmd = app.add_subcommand("check", "validate a scenario without running it");
  check_cmd->add_option("scenario", check_path, "scenario YAML file")->required();
  check_cmd->add_option("--set", check_sets, "override a scenario key: key=value");
  std::string check_write;
  check_cmd->add_option("--write-config", check_write, "write the resolved run_config.json that plant_server and controller_client read (systemd units)");
  bool check_insecure = false;
  check_cmd->add_flag("--insecure", check_insecure, "--write-config: allow a deployment without DDS-Security");

  hilnet::ModelOptions model;
  bool linearize = false;
  CLI::App* model_cmd = app.add_subcommand("model", "write the emulated plant's linearisation (JSON or .mat)");
  model_cmd->add_option("plant", model.plant, "plant kind: bearing | stepper | stage")->required();
  model_cmd->add_option("--set", model.overrides, "override a plant parameter: key=value (repeatable)");
  model_cmd->add_flag("--linearize", linearize, "linearise at the operating point (the only mode, and the default)");
  model_cmd->add_option("--out", model.out_path, "output file, .json or .mat")->required();

  hilnet::ControlOptions control;
  CLI::App* control_cmd = app.add_subcommand("control", "list a running plant's controllers, hand control over, tune one live");
  control_cmd->add_option("action", control.action, "list | activate | standby | shadow | exit | set")->required();
  control_cmd->add_option("plant", control.plant, "the plant's instance name (e.g. bearing)")->required();
  control_cmd->add_option("controller", control.controller, "the controller's name (all but list)");
  control_cmd->add_option("settings", control.settings, "set: key=value ...; activate: bumpless=off to hand over without bumpless transfer");
  control_cmd->add_option("--domain", control.domain, "DDS domain of the run (hilnet run prints it)");
  std::string control_scenario;
  control_cmd->add_option("--scenario", control_scenario,
                          "a run over transport: socketcan: its scenario (the bus, and which node each controller is)");
  std::vector<std::string> control_sets;
  control_cmd->add_option("--set", control_sets, "with --scenario: the run's overrides, key=value (repeatable)");
  control_cmd->add_option("--previous", control.previous, "activate: what the active one becomes: standby | shadow | exit");
  control_cmd->add_option("--lead", control.lead_s, "activate: seconds from the plant's newest sample to the hand-over");
  control_cmd->add_option("--listen", control.listen_s, "seconds to gather the controllers' statuses");
  control_cmd->add_option("--timeout", control.timeout_s, "seconds to wait for the target and its answer");
  control_cmd->add_option("--dds-profile", control.dds_profile, "this host's DDS configuration (hilnet dds-profile)");
  control_cmd->add_flag("--json", control.json, "list: JSON instead of a table");
  control_cmd->add_option("--security-dir", control.security_dir, "a secured run's security directory (RUN/security)");
  std::string control_transport;
  control_cmd->add_option("--transport", control_transport, kVendorHelp)
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  control_cmd->add_option("--identity", control.identity, "with --security-dir: the identity to act as (an operator's)");

  std::string bode_run, bode_out;
  CLI::App* bode_cmd = app.add_subcommand("bode", "loop transmission of a run with a stepped sine at the junction, against the model");
  bode_cmd->add_option("run_dir", bode_run, "run directory (of bearing_bode.yaml or the like)")->required();
  bode_cmd->add_option("--out", bode_out, "output JSON file")->required();

  hilnet::SweepOptions sweep;
  CLI::App* sweep_cmd = app.add_subcommand("sweep", "run a scenario over a grid of parameter values, in parallel");
  sweep_cmd->add_option("scenario", sweep.scenario_path, "scenario YAML file");
  sweep_cmd->add_option("--param", sweep.params, "KEY=START:STEP:STOP or KEY=V1,V2,... (repeatable: a grid)");
  sweep_cmd->add_option("--set", sweep.overrides, "override a scenario key for every run: key=value");
  sweep_cmd->add_option("--plot", sweep.plot, "a summary field to plot against the first parameter (default: every metrics.*)");
  sweep_cmd->add_option("--jobs", sweep.jobs, "runs at once (default: as the cores allow)");
  sweep_cmd->add_option("--out", sweep.out_dir, "sweep directory");
  bool sweep_array = false;
  sweep_cmd->add_flag("--array", sweep_array, "write the sweep as an array job (Slurm, GNU parallel) into --out instead of running it");
  std::string sweep_gather;
  sweep_cmd->add_option("--gather", sweep_gather, "make sweep.csv, sweep.json and the plots from an array job's runs in DIR");
  std::string sweep_outputs = "summary";
  sweep_cmd->add_option("--outputs", sweep_outputs, "what each run keeps: summary (default) | csv | all")
      ->check(CLI::IsMember({"summary", "csv", "all"}));

  hilnet::MarginOptions margin;
  CLI::App* margin_cmd = app.add_subcommand("margin", "bisect one parameter for the largest value that keeps the loop stable");
  margin_cmd->add_option("scenario", margin.scenario_path, "scenario YAML file")->required();
  margin_cmd->add_option("--param", margin.param, "KEY or KEY=LO:HI (e.g. link.delay_us)")->required();
  margin_cmd->add_option("--set", margin.overrides, "override a scenario key for every run: key=value");
  margin_cmd->add_option("--tolerance", margin.tolerance, "stop when the bracket is this fraction of its top (default 0.01)");
  margin_cmd->add_option("--out", margin.out_path, "output JSON file")->required();

  hilnet::BudgetOptions budget;
  CLI::App* budget_cmd = app.add_subcommand("budget", "the bearing loop's phase at the crossover, source by source");
  budget_cmd->add_option("scenario", budget.scenario_path, "scenario YAML file")->required();
  budget_cmd->add_option("--set", budget.overrides, "override a scenario key: key=value");
  budget_cmd->add_option("--run", budget.run_dir, "a run of it with a stepped sine (its bode.json): the measured total");
  budget_cmd->add_option("--at-hz", budget.at_hz, "frequency (default: the model's crossover)");
  budget_cmd->add_option("--out", budget.out_path, "also write the budget as JSON");

  std::string report_dir;
  CLI::App* report_cmd = app.add_subcommand("report", "one self-contained HTML page of a run or sweep directory");
  report_cmd->add_option("dir", report_dir, "run or sweep directory")->required();

  std::string dbc_out;
  CLI::App* dbc_cmd = app.add_subcommand("can-dbc", "write the DBC file of hilnet's CAN frames (idl/hilnet_can.dbc)");
  dbc_cmd->add_option("--out", dbc_out, "output .dbc file")->required();
  hilnet::CanLogOptions can_log;
  CLI::App* can_log_cmd = app.add_subcommand("can-log", "decode a candump -L log per a DBC; the bus load of that traffic");
  can_log_cmd->add_option("log", can_log.log_path, "candump -L output")->required();
  can_log_cmd->add_option("--dbc", can_log.dbc_path, "DBC file")->required();
  can_log_cmd->add_option("--bitrate", can_log.bitrate_bps, "bit rate, bit/s (default 1e6)");
  can_log_cmd->add_flag("--exact", can_log.exact, "exact bit stuffing (canbusload -e), else worst case");
  can_log_cmd->add_option("--csv", can_log.csv_path, "write every frame decoded");

  hilnet::HostProfile profile;
  std::string profile_server, profile_out, profile_transport = "fastdds";
  CLI::App* profile_cmd = app.add_subcommand("dds-profile", "write a host's DDS configuration for plant and controllers on separate hosts");
  profile_cmd->add_option("--transport", profile_transport,
                          "fastdds (a participant profile) or cyclonedds (a domain configuration; initial_peers only)")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  profile_cmd->add_option("--discovery", profile.discovery,
                          "discovery_server | initial_peers, or server: the Discovery Server's own profile");
  profile_cmd->add_option("--address", profile.address, "this host's IPv4 address (the only one DDS uses)")->required();
  profile_cmd->add_option("--server", profile_server, "discovery_server: ADDRESS[:PORT] of the Discovery Server");
  profile_cmd->add_option("--peer", profile.peers, "initial_peers: another host's address (repeat)");
  profile_cmd->add_option("--out", profile_out, "output .xml file")->required();

  hilnet::NetnsTestOptions netns;
  CLI::App* netns_cmd = app.add_subcommand("netns-test", "the bearing loop across three network-namespace hosts, next to loopback (./hilnet netns-test)");
  netns_cmd->add_option("--out", netns.out_dir, "output directory (summary.json, veth/, loopback/)")->required();
  netns_cmd->add_option("--scenario", netns.scenario, "default: deploy/scenarios/bearing_netns.yaml");
  netns_cmd->add_option("--set", netns.overrides, "override a scenario key, key=value (repeatable)");

  hilnet::ScaleOptions scale;
  CLI::App* scale_cmd = app.add_subcommand("scale", "N loops of a scenario at once on this host, N = 1, 2, ... until they break");
  scale_cmd->add_option("scenario", scale.scenario_path, "scenario YAML file (real time)")->required();
  scale_cmd->add_option("--max-loops", scale.max_loops, "largest N (default 8)");
  scale_cmd->add_option("--broken-miss-rate", scale.broken_miss_rate, "a loop missing more deadlines than this breaks the set (default 0.05)");
  scale_cmd->add_option("--set", scale.overrides, "override a scenario key, key=value (repeatable)");
  scale_cmd->add_option("--out", scale.out_dir, "output directory (scale.csv, scale.json, scale.png)")->required();

  CLI11_PARSE(app, argc, argv);
  try {
    if (*run_cmd && hilnet::is_study_file(run.scenario_path)) {
      const auto summary = hilnet::run_study(run.scenario_path, run.overrides, run.out_dir);
      std::cout << hilnet::human_study_summary(summary, run.out_dir);
      return 0;
    }
    if (*run_cmd) {
      run.outputs = hilnet::parse_run_outputs(run_outputs);
      run.progress = !run.quiet && hilnet::stdout_is_terminal();
      const auto summary = hilnet::run_scenario(run);
      if (run.quiet) std::cout << run.out_dir << "/summary.json\n";
      else std::cout << hilnet::human_summary(summary, run.out_dir);
      if (summary.value("interrupted", false)) {
        std::fprintf(stderr, "hilnet: run interrupted after %llu of %llu samples\n",
                     static_cast<unsigned long long>(summary["samples"].get<uint64_t>()),
                     static_cast<unsigned long long>(summary["samples_planned"].get<uint64_t>()));
        return 130;
      }
      return 0;
    }
    if (*scope_cmd) {
      hilnet::parse_listen_address(scope_listen, scope);
      if (!scope_token_file.empty()) {
        std::ifstream in(scope_token_file);
        std::getline(in, scope.token);
        if (scope.token.size() != 32 || scope.token.find_first_not_of("0123456789abcdef") != std::string::npos) {
          std::fprintf(stderr, "hilnet scope: --token-file %s: expected 32 hex digits\n", scope_token_file.c_str());
          return 2;
        }
        scope.token_file = scope_token_file;
      }
      scope.transport = vendor(scope_transport, !scope.security_dir.empty());
      static std::atomic<bool> stop{false};
      std::signal(SIGINT, [](int) { stop.store(true); });
      std::signal(SIGTERM, [](int) { stop.store(true); });
      return hilnet::run_scope(scope, stop);
    }
    if (*echo_cmd) {
      hilnet::parse_echo_topic(echo_topic, echo);
      echo.transport = vendor(echo_transport, !echo.security_dir.empty());
      static std::atomic<bool> stop{false};
      std::signal(SIGINT, [](int) { stop.store(true); });
      std::signal(SIGTERM, [](int) { stop.store(true); });
      return hilnet::run_echo(echo, stop);
    }
    if (*control_cmd) {
      if (control.action != "list" && control.controller.empty()) {
        std::fprintf(stderr, "hilnet control %s: name the controller\n", control.action.c_str());
        return 2;
      }
      if (!control_scenario.empty()) {
        const hilnet::Scenario s = hilnet::load_scenario(control_scenario, control_sets);
        if (s.transport == hilnet::TransportKind::kSocketCan) return hilnet::run_control_on_bus(control, s);
        std::fprintf(stderr, "hilnet control --scenario: %s runs over %s; name its --domain instead\n", control_scenario.c_str(),
                     hilnet::to_string(s.transport));
        return 2;
      }
      if (control_cmd->count("--domain") == 0) {
        std::fprintf(stderr, "hilnet control: --domain (a run over DDS) or --scenario (a run on a CAN bus) is required\n");
        return 2;
      }
      control.transport = vendor(control_transport, !control.security_dir.empty());
      return hilnet::run_control(control);
    }
    if (*sweep_cmd) {
      sweep.outputs = hilnet::parse_run_outputs(sweep_outputs);
      if (!sweep_gather.empty() && (sweep_array || !sweep.scenario_path.empty() || !sweep.params.empty())) {
        std::fprintf(stderr, "hilnet sweep --gather DIR: takes nothing else (the plan is DIR/sweep_plan.json)\n");
        return 2;
      }
      if (sweep_gather.empty() && (sweep.scenario_path.empty() || sweep.params.empty() || sweep.out_dir.empty())) {
        std::fprintf(stderr, "hilnet sweep: SCENARIO --param KEY=... --out DIR [--array], or --gather DIR\n");
        return 2;
      }
      if (sweep_array) {
        std::cout << hilnet::write_array_job(hilnet::plan_sweep(sweep), sweep.out_dir, hilnet::binary_dir() + "/hilnet") << "\n";
        return 0;
      }
      if (!sweep_gather.empty()) sweep.out_dir = sweep_gather;
      const auto j = sweep_gather.empty() ? hilnet::run_sweep(sweep) : hilnet::gather_sweep(sweep_gather);
      std::cout << sweep.out_dir << "/sweep.csv: " << j["runs"].size() << " runs (" << j["failed_runs"] << " failed) in "
                << static_cast<int>(j.value("elapsed_s", 0.0)) << " s, " << j["plots"].size() << " plots\n";
      return j["failed_runs"].get<long>() == 0 ? 0 : 1;
    }
    if (*margin_cmd) {
      const auto j = hilnet::run_margin(margin);
      std::cout << margin.param << ": critical value " << j["critical_value"] << " +- " << j["tolerance"];
      if (j.contains("model_critical_value")) {
        std::cout << " (model " << j["model_critical_value"] << ", " << 100.0 * j["model_relative_error"].get<double>() << " %)";
      }
      std::cout << "\n";
      return 0;
    }
    if (*scale_cmd) {
      const auto j = hilnet::run_scale(scale);
      std::cout << scale.out_dir << "/scale.csv: " << j["rows"].size() << " loop counts; breaks at "
                << (j["breaks_at_loops"].is_null() ? std::string("none up to --max-loops") : j["breaks_at_loops"].dump())
                << "\n";
      return 0;
    }
    if (*netns_cmd) {
      const auto j = hilnet::run_netns_test(netns);
      std::cout << hilnet::human_netns_summary(j, netns.out_dir);
      return 0;
    }
    if (*profile_cmd) {
      const auto colon = profile_server.find(':');
      profile.server_address = profile_server.substr(0, colon);
      if (colon != std::string::npos) profile.server_port = std::stoi(profile_server.substr(colon + 1));
      if (profile_transport == "cyclonedds") {
        if (profile.discovery != "initial_peers") {
          throw hilnet::ConfigError("dds-profile: --transport cyclonedds discovers by --discovery initial_peers only");
        }
        hilnet::host_profile_xml(profile);  // checks every address first
        std::ofstream(profile_out) << hilnet::cyclonedds::host_config_xml(profile.address, profile.peers);
        std::cout << profile_out << " (Cyclone DDS domain configuration)\n";
        return 0;
      }
      // --discovery server: the Discovery Server's own profile, bound to --address.
      const std::string xml = profile.discovery == "server"
                                  ? hilnet::discovery_server_profile_xml(profile.address, profile.server_port)
                                  : hilnet::host_profile_xml(profile);  // checks every field first
      std::ofstream(profile_out) << xml;
      std::cout << profile_out << (profile.discovery == "server" ? " (fast-discovery-server -x)" : " (participant profile hilnet_host)")
                << "\n";
      return 0;
    }
    if (*dbc_cmd) {
      std::ofstream(dbc_out) << hilnet::make_dbc();
      std::cout << dbc_out << "\n";
      return 0;
    }
    if (*can_log_cmd) {
      std::cout << hilnet::analyse_can_log(can_log).dump(2) << "\n";
      return 0;
    }
    if (*report_cmd) {
      std::cout << hilnet::write_report(report_dir) << "\n";
      return 0;
    }
    if (*budget_cmd) {
      std::cout << hilnet::human_budget(hilnet::phase_budget(budget));
      return 0;
    }
    if (*bode_cmd) {
      const auto b = hilnet::run_bode(bode_run, bode_out);
      std::cout << hilnet::human_bode_summary(b, bode_out);
      return 0;
    }
    if (*model_cmd) {
      hilnet::write_linear_model(model);
      std::cout << model.out_path << "\n";
      return 0;
    }
    if (*check_cmd && hilnet::is_study_file(check_path)) {
      const std::size_t runs = hilnet::check_study(check_path, check_sets);
      std::cout << check_path << ": ok (" << runs << " runs)\n";
      return 0;
    }
    if (*check_cmd) {
      const auto s = hilnet::load_scenario(check_path, check_sets);
      if (s.security.enabled && !s.security.dir.empty()) hilnet::verify_security_dir(s, s.security.dir);
      if (!s.security.enabled && !check_write.empty() && !check_insecure) {
        throw hilnet::ConfigError(check_path + ": security: off: a deployment runs secured (--set security=on --set "
                                  "security.dir=DIR, docs/deploy.md), or say --insecure");
      }
      if (s.data_sharing && hilnet::uses_vendor(s, hilnet::TransportKind::kCycloneDds) && !check_write.empty()) {
        // Cyclone's shared memory needs iceoryx's broker, which only hilnet run starts.
        throw hilnet::ConfigError(check_path + ": dds.data_sharing: true over transport: cyclonedds needs the iceoryx "
                                  "broker that hilnet run starts; a deployment ships no iox-roudi unit (keep it off)");
      }
      if (s.security.enabled && s.security.dir.empty() && !check_write.empty()) {
        // The processes of a deployment find no CA of a run: fail closed here.
        throw hilnet::ConfigError(check_path + ": security: on, but no security.dir: the processes of a deployment need "
                                  "the CA and identities made beforehand (--set security.dir=DIR, docs/deploy.md)");
      }
      std::cout << check_path << ": ok (" << hilnet::to_string(s.mode) << ", " << s.session.samples << " samples, controller "
                << s.controller().name << ", transport " << hilnet::to_string(s.transport);
      if (s.transport == hilnet::TransportKind::kSocketCan) std::cout << " " << s.can.interface << " at " << static_cast<long>(s.can.bitrate_bps) << " bit/s";
      if (!s.hosts.empty()) std::cout << ", " << s.hosts.size() << " hosts, discovery " << s.discovery;
      std::cout << ")\n";
      if (!check_write.empty()) {
        std::ofstream(check_write) << s.tree.dump(2) << "\n";
        std::cout << check_write << "\n";
      }
      return 0;
    }
  } catch (const hilnet::ConfigError& e) {
    std::fprintf(stderr, "hilnet: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hilnet: %s\n", e.what());
    return 1;
  }
  return 0;
}
