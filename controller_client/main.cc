// controller_client: runs one controller against a plant over the transport.
#include "common/realtime_thread.h"
#include "controller_client/client_loop.h"
#include "controller_client/controller_core.h"
#include "deploy/cli/process_setup.h"
#include "transport/fastdds/fastdds_transport.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

double percentile_us(std::vector<int64_t> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
  return static_cast<double>(v[i]) * 1e-3;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hilnet controller client"};
  std::string config_path, out_dir;
  int domain = 0;
  double descriptor_timeout_s = 20.0;
  app.add_option("--config", config_path, "resolved run configuration (run_config.json)")->required();
  app.add_option("--out", out_dir, "run directory for controller_stats.json");
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--descriptor-timeout", descriptor_timeout_s, "seconds to wait for the plant's descriptor");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const hilnet::Scenario s = hilnet::load_run_config(config_path);
    auto endpoint = hilnet::fastdds::make_controller_endpoint(hilnet::dds_options(s, domain));
    hilnet::PlantDescriptor plant;
    if (!endpoint->read_descriptor(plant, descriptor_timeout_s)) {
      std::fprintf(stderr, "controller_client: no plant descriptor for '%s' within %.1f s\n", s.instance.c_str(),
                   descriptor_timeout_s);
      return 3;
    }
    hilnet::ControllerCore core(s.controller, plant);  // refuses to start on a misfit
    const std::string warnings = hilnet::apply_realtime_settings(s.controller_thread);
    if (!warnings.empty()) std::fprintf(stderr, "controller_client: warning: %s", warnings.c_str());
    hilnet::ClientStats stats =
        hilnet::run_client(core, *endpoint, s.controller_idle_exit_s, s.session.samples, g_stop);
    if (!out_dir.empty()) {
      nlohmann::json j = {{"controller", s.controller.name},
                          {"steps", stats.steps},
                          {"repeats", stats.repeats},
                          {"plant_finished", stats.plant_finished},
                          {"idle_exit", stats.idle_exit},
                          {"max_gap_between_steps_us", static_cast<double>(stats.max_gap_ns) * 1e-3},
                          {"max_stall_us", static_cast<double>(stats.max_stall_ns) * 1e-3},
                          {"step_us", {{"p50", percentile_us(stats.step_ns, 0.5)},
                                       {"p99", percentile_us(stats.step_ns, 0.99)},
                                       {"max", percentile_us(stats.step_ns, 1.0)}}}};
      std::ofstream(out_dir + "/controller_stats.json") << j.dump(2) << "\n";
    }
    if (stats.idle_exit) std::fprintf(stderr, "controller_client: no measurements for %.1f s, exiting\n", s.controller_idle_exit_s);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "controller_client: %s\n", e.what());
    return 2;
  }
}
