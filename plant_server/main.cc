// plant_server: emulates one plant and serves it over the transport.
#include "common/realtime_thread.h"
#include "plant_server/bearing_plant.h"
#include "plant_server/plant_report.h"
#include "plant_server/plant_session.h"
#include "plant_server/telemetry.h"
#include "plant_server/sample_log.h"
#include "plant_server/server_loop.h"
#include "run/endpoints.h"
#include "run/run_config.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <thread>

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hilnet plant server"};
  std::string config_path, out_dir;
  int domain = 0;
  double connect_timeout_s = 20.0;
  app.add_option("--config", config_path, "resolved run configuration (run_config.json)")->required();
  std::string config_sha256;
  app.add_option("--config-sha256", config_sha256, "refuse a configuration whose SHA-256 is not this (hilnet run passes it)");
  app.add_option("--out", out_dir, "run directory for samples.csv and plant_stats.json")->required();
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--connect-timeout", connect_timeout_s, "seconds to wait for a controller");
  std::string dds_profile, dds_profile_name = "hilnet_loopback";
  app.add_option("--dds-profile", dds_profile, "this host's DDS configuration: a Fast DDS XML profile, or a Cyclone DDS domain configuration (default: loopback)");
  app.add_option("--dds-profile-name", dds_profile_name, "Fast DDS: the participant profile in that file");
  std::string progress_file;
  app.add_option("--progress-file", progress_file, "also write the loop's progress to this file, 4 times a second (hilnet run's progress line)");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const hilnet::Scenario s = hilnet::load_run_config(config_path, config_sha256);
    const std::unique_ptr<hilnet::PlantModel> model = hilnet::make_plant(s);
    const hilnet::PlantModel& plant = *model;
    hilnet::PlantSession session(plant, s.session);
    const hilnet::PlantDescriptor descriptor = plant.descriptor(s.instance, s.sample_rate_hz);

    hilnet::DdsOptions dds = hilnet::dds_options(s, domain);
    if (!dds_profile.empty()) {
      dds.profile_file = dds_profile;
      dds.profile_name = dds_profile_name;
    }
    dds.identity = "plant";
    hilnet::PlantSide side = hilnet::make_plant_side(s, dds, descriptor);
    hilnet::PlantEndpoint* const endpoint = side.endpoint.get();
    hilnet::can::CanPlantEndpoint* const can_endpoint = side.can;
    endpoint->publish_descriptor(descriptor);
    endpoint->publish_status({0, hilnet::PlantState::kStarting});
    // Start only once every controller the scenario names has matched: the
    // first to match may be a shadow, and a lockstep plant that starts on it
    // waits for an owner that has not joined yet, declares it lost and runs
    // the rotor into a face. A controller security keeps out never matches.
    int expected = 0;
    for (const auto& c : s.controllers) expected += (!s.security.enabled || c.authorised) ? 1 : 0;
    const int matched = endpoint->wait_for_controllers(expected, connect_timeout_s);
    if (matched == 0) {
      std::fprintf(stderr, "plant_server: no controller matched within %.1f s\n", connect_timeout_s);
      return 3;
    }
    if (matched < expected) {
      std::fprintf(stderr, "plant_server: warning: %d of %d controllers matched within %.1f s; starting anyway\n",
                   matched, expected, connect_timeout_s);
    }
    std::fprintf(stderr, "plant_server: %d controller(s) matched, %s run of %llu samples at %.0f Hz\n", matched,
                 hilnet::to_string(s.mode), static_cast<unsigned long long>(s.session.samples), s.sample_rate_hz);
    // Started before the loop thread's real-time settings, which it must not
    // inherit (SCHED_FIFO, the loop's CPU). A bus has no room for telemetry;
    // over DDS a scope may attach at any time.
    std::optional<hilnet::TelemetryPublisher> telemetry;
    if (can_endpoint == nullptr) telemetry.emplace(session, descriptor, *endpoint, progress_file);
    const std::string warnings = hilnet::apply_realtime_settings(s.plant_thread);
    if (!warnings.empty()) std::fprintf(stderr, "plant_server: warning: %s", warnings.c_str());

    // Warm-up traffic until every expected controller has answered: the plant can see
    // a controller's writer while that writer does not yet see the plant's
    // reader (seen across vendors), and a run started then goes without that
    // controller. In real time it also warms the connection for
    // realtime.start_delay_s (the first writes of a connection are slow).
    const int answers = hilnet::warm_up_link(*endpoint, s.mode == hilnet::RunMode::kRealtime ? s.realtime.start_delay_s : 0.0,
                                             expected, connect_timeout_s);
    if (answers < expected) {
      std::fprintf(stderr, "plant_server: warning: %d of %d controllers answered warm-up traffic\n", answers, expected);
    }
    hilnet::RealtimeLoopStats rt;
    int64_t loop_start_ns = hilnet::monotonic_ns();
    if (s.mode == hilnet::RunMode::kLockstep) {
      std::ofstream(out_dir + "/plant_started.json") << nlohmann::json{{"t0_monotonic_ns", hilnet::monotonic_ns()}}.dump() << "\n";
      hilnet::EndpointLockstepPeer peer(*endpoint, s.lockstep);
      hilnet::run_lockstep(session, peer, s.lockstep, s.link, g_stop);
    } else {
      const int64_t t0_ns = hilnet::monotonic_ns() + 1'000'000;
      // The orchestrator schedules faults on the plant's clock from this file.
      std::ofstream(out_dir + "/plant_started.json") << nlohmann::json{{"t0_monotonic_ns", t0_ns}}.dump() << "\n";
      loop_start_ns = hilnet::monotonic_ns();
      rt = hilnet::run_realtime(session, *endpoint, s.realtime, s.link, t0_ns, g_stop);
    }
    const double loop_wall_s = static_cast<double>(hilnet::monotonic_ns() - loop_start_ns) * 1e-9;
    if (telemetry) telemetry->finish();
    const auto& c = session.counters();
    if (c.watchdog_trips > 0) {
      std::fprintf(stderr, "plant_server: watchdog tripped at t=%.6f s (last valid command at t=%.6f s): coils off\n",
                   c.watchdog_trip_s, c.last_valid_command_s);
    }
    if (c.hold_expiries > 0) {
      std::fprintf(stderr, "plant_server: no valid command for %llu samples (last at t=%.6f s): safe state\n",
                   static_cast<unsigned long long>(s.session.hold_last_command_samples), c.last_valid_command_s);
    }
    if (c.contact_samples > 0) {
      std::fprintf(stderr, "plant_server: %s at t=%.6f s\n", plant.constraint_message().c_str(), c.first_contact_s);
    }
    hilnet::PlantStatus status{session.samples_taken() ? session.samples_taken() - 1 : 0, hilnet::PlantState::kFinished,
                               c.rejected_commands, c.clamped_commands, c.stale_commands, c.watchdog_trips};
    endpoint->publish_status(status);

    hilnet::write_samples_csv(session, descriptor, out_dir + "/samples.csv");
    nlohmann::json stats = hilnet::plant_stats_json(session, descriptor, s.mode == hilnet::RunMode::kRealtime ? &rt : nullptr);
    stats["interrupted"] = g_stop.load();
    stats["loop_wall_s"] = loop_wall_s;  // the loop alone: from the first sample to the last (lockstep's throughput)
    stats["participants_refused"] = endpoint->participants_refused();
    if (can_endpoint != nullptr) {
      nlohmann::json bus = hilnet::can_bus_json(can_endpoint->bus_stats());
      bus["interface"] = s.can.interface;
      bus["bitrate_bps"] = s.can.bitrate_bps;
      bus["fd"] = s.can.fd;
      bus["data_bitrate_bps"] = s.can.data_bitrate_bps;
      // Per controller node: what the plant heard of it.
      nlohmann::json nodes = nlohmann::json::object();
      const auto heard = can_endpoint->node_stats();
      for (const auto& slot : s.controllers) {
        if (slot.settings.controller_id > hilnet::can::kMaxNodes) continue;
        const auto& n = heard[slot.settings.controller_id];
        nodes[slot.name] = {{"node", slot.settings.controller_id}, {"commands", n.commands}, {"heartbeats", n.heartbeats},
                            {"max_heartbeat_gap_s", n.max_heartbeat_gap_s}, {"heartbeat_losses", n.heartbeat_losses},
                            {"commands_without_heartbeat", n.commands_without_heartbeat}};
      }
      bus["nodes"] = nodes;
      stats["can_bus"] = bus;
    }
    std::ofstream(out_dir + "/plant_stats.json") << stats.dump(2) << "\n";
    // Give a reliable status time to reach the controller before the participant goes.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    return g_stop.load() ? 130 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plant_server: %s\n", e.what());
    return 2;
  }
}
