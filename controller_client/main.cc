// controller_client: runs one controller against a plant over the transport.
#include "common/percentile.h"
#include "common/realtime_thread.h"
#include "common/untrusted_text.h"
#include "controller_client/client_loop.h"
#include "controller_client/control_agent.h"
#include "controller_client/controller_core.h"
#include "run/endpoints.h"
#include "run/run_config.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <thread>

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

double percentile_us(const std::vector<int64_t>& ns, double q) { return static_cast<double>(hilnet::percentile(ns, q)) * 1e-3; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hilnet controller client"};
  std::string config_path, out_dir;
  int domain = 0;
  double descriptor_timeout_s = 20.0;
  std::size_t slot_index = 0;
  app.add_option("--config", config_path, "resolved run configuration (run_config.json)")->required();
  std::string config_sha256;
  app.add_option("--config-sha256", config_sha256, "refuse a configuration whose SHA-256 is not this (hilnet run passes it)");
  app.add_option("--out", out_dir, "run directory for controller_stats.json");
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--descriptor-timeout", descriptor_timeout_s, "seconds to wait for the plant's descriptor");
  app.add_option("--slot", slot_index, "which of the scenario's controllers (0: the first)");
  std::string dds_profile, dds_profile_name = "hilnet_loopback";
  app.add_option("--dds-profile", dds_profile, "this host's DDS configuration: a Fast DDS XML profile, or a Cyclone DDS domain configuration (default: loopback)");
  app.add_option("--dds-profile-name", dds_profile_name, "Fast DDS: the participant profile in that file");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const hilnet::Scenario s = hilnet::load_run_config(config_path, config_sha256);
    if (slot_index >= s.controllers.size()) {
      std::fprintf(stderr, "controller_client: --slot %zu: the scenario has %zu controllers\n", slot_index, s.controllers.size());
      return 2;
    }
    const hilnet::ControllerSlot& slot = s.controllers[slot_index];
    hilnet::DdsOptions dds = hilnet::dds_options(s, domain);
    if (!dds_profile.empty()) {
      dds.profile_file = dds_profile;
      dds.profile_name = dds_profile_name;
    }
    dds.ownership_strength = slot.strength;
    dds.identity = slot.name;
    // The plant the run configures, as its descriptor says it.
    const hilnet::PlantDescriptor expected = hilnet::make_plant(s)->descriptor(s.instance, s.sample_rate_hz);
    // The law is built before the endpoint exists: the plant starts once every
    // controller's writer has matched, and a law that takes time to build (a
    // Python module importing numpy, an LQG design) would otherwise miss the
    // first samples. The descriptor accepted below must equal `expected`.
    auto core = std::make_unique<hilnet::ControllerCore>(slot.settings, expected);  // refuses to start on a misfit
    std::unique_ptr<hilnet::ControllerEndpoint> endpoint;
    try {
      endpoint = hilnet::make_controller_side(s, dds, expected, slot);
    } catch (const hilnet::SecurityRefused& e) {
      // A controller whose signed permissions do not grant it the plant's
      // topics cannot join or create its command writer at all.
      std::fprintf(stderr, "controller_client: %s: %s (not authorised)\n", slot.name.c_str(), e.what());
      return 4;
    }
    // The descriptor's scales turn counts into SI: one that differs from the
    // plant the run configures (forged, or another run's) is refused, and the
    // controller waits for the real one. It is read once: a descriptor
    // published later never changes a running controller's scales.
    hilnet::PlantDescriptor plant;
    uint64_t descriptors_refused = 0;
    const int64_t descriptor_deadline_ns = hilnet::monotonic_ns() + static_cast<int64_t>(descriptor_timeout_s * 1e9);
    while (true) {
      const double left_s = static_cast<double>(descriptor_deadline_ns - hilnet::monotonic_ns()) * 1e-9;
      if (left_s <= 0 || !endpoint->read_descriptor(plant, left_s)) {
        std::fprintf(stderr, "controller_client: no plant descriptor for '%s' within %.1f s\n", s.instance.c_str(),
                     descriptor_timeout_s);
        return 3;
      }
      const std::string difference = hilnet::descriptor_difference(plant, expected);
      if (difference.empty()) {
        endpoint->pin_plant();  // its writer is the plant: measurements and statuses only from there
        break;
      }
      // The text comes from whoever wrote the descriptor: encoded, short, and
      // only the first few.
      if (++descriptors_refused <= 3) {
        const std::string shown = hilnet::untrusted::for_terminal(difference.substr(0, 160));
        std::fprintf(stderr, "controller_client: refused a plant descriptor unlike the run's plant (%s)\n", shown.c_str());
      }
    }
    hilnet::AgentSettings agent_settings;
    agent_settings.name = slot.name;
    agent_settings.strength = slot.strength;
    for (const auto& other : s.controllers) agent_settings.strongest_configured = std::max(agent_settings.strongest_configured, other.strength);
    agent_settings.params = slot.params;
    agent_settings.settings = slot.settings;
    agent_settings.sample_rate_hz = s.sample_rate_hz;
    agent_settings.scheduled = s.swaps;
    agent_settings.scheduled.insert(agent_settings.scheduled.end(), s.tunings.begin(), s.tunings.end());
    hilnet::ControlBoard board(slot.role);
    hilnet::ControlAgent agent(agent_settings, *endpoint, board, plant, std::move(core));
    std::atomic<bool> loop_done{false};
    std::thread control_thread([&] { agent.run(loop_done); });
    hilnet::RealtimeSettings loop_thread = s.controller_thread;
    if (slot.cpu >= 0) loop_thread.cpu = slot.cpu;  // a hot standby on the other CPU
    const std::string warnings = hilnet::apply_realtime_settings(loop_thread);
    if (!warnings.empty()) std::fprintf(stderr, "controller_client: warning: %s", warnings.c_str());
    hilnet::ClientSettings loop_settings;
    loop_settings.idle_exit_s = s.controller_idle_exit_s;
    loop_settings.expected_steps = s.session.samples;
    loop_settings.period_s = 1.0 / s.sample_rate_hz;
    loop_settings.bumpless = slot.bumpless;
    hilnet::ClientStats stats = hilnet::run_client(agent.current(), *endpoint, loop_settings, board, g_stop);
    loop_done.store(true);
    control_thread.join();
    if (!out_dir.empty()) {
      nlohmann::json requests = nlohmann::json::array();
      for (const auto& h : agent.handled()) {
        requests.push_back({{"id", h.request.id},
                            {"action", static_cast<int>(h.request.action)},
                            {"args", h.request.args},
                            {"at_seq", h.request.at_seq},
                            {"result", h.result},
                            {"design_us", h.design_us},
                            {"received_at_seq", h.received_at_seq == hilnet::kNoSeq ? -1.0 : static_cast<double>(h.received_at_seq)}});
      }
      const uint64_t switched = board.core_switched_at_seq.load();
      nlohmann::json j = {{"controller", slot.name},
                          {"controller_id", slot.settings.controller_id},
                          {"final_role", hilnet::role_name(static_cast<hilnet::ControllerRole>(board.role.load()))},
                          {"final_strength", agent.strength()},
                          {"steps", stats.steps},
                          {"published", stats.published},
                          {"takeovers", stats.takeovers},
                          {"repeats", stats.repeats},
                          {"samples_missed", stats.samples_missed},
                          {"plant_finished", stats.plant_finished},
                          {"idle_exit", stats.idle_exit},
                          {"exited_on_request", stats.exited_on_request},
                          {"parameters_switched_at_seq", switched == hilnet::kNoSeq ? -1.0 : static_cast<double>(switched)},
                          {"requests", requests},
                          {"law_failure", stats.law_failure.empty() ? nlohmann::json(nullptr)
                                                                    : nlohmann::json{{"at_seq", stats.law_failed_at_seq}, {"error", stats.law_failure}}},
                          {"max_gap_between_steps_us", static_cast<double>(stats.max_gap_ns) * 1e-3},
                          {"max_stall_us", static_cast<double>(stats.max_stall_ns) * 1e-3},
                          {"refused", {{"measurements", stats.measurements_refused},
                                       {"seq_resyncs", stats.seq_resyncs},
                                       {"finished_statuses", stats.finished_statuses_refused},
                                       {"descriptors", descriptors_refused},
                                       {"foreign_samples", endpoint->foreign_samples()},
                                       {"participants", endpoint->participants_refused()}}},
                          {"step_us", {{"p50", percentile_us(stats.step_ns, 0.5)},
                                       {"p99", percentile_us(stats.step_ns, 0.99)},
                                       {"max", percentile_us(stats.step_ns, 1.0)}}}};
      // On the bus: what this node's own model of it saw, and what its sends suffered.
      if (const auto* on_bus = dynamic_cast<const hilnet::can::CanControllerEndpoint*>(endpoint.get())) {
        j["can_bus"] = hilnet::can_bus_json(on_bus->bus_stats());
      }
      const std::string file = slot_index == 0 ? "/controller_stats.json" : "/controller_stats_" + slot.name + ".json";
      std::ofstream(out_dir + file) << j.dump(2) << "\n";
    }
    if (!stats.law_failure.empty()) {
      // Stopped answering: the plant's watchdog puts the plant safe.
      std::fprintf(stderr, "controller_client: %s: control law failed at sample %llu: %s\n", slot.name.c_str(),
                   static_cast<unsigned long long>(stats.law_failed_at_seq), stats.law_failure.c_str());
      return 5;
    }
    if (stats.idle_exit) std::fprintf(stderr, "controller_client: no measurements for %.1f s, exiting\n", s.controller_idle_exit_s);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "controller_client: %s\n", e.what());
    return 2;
  }
}
