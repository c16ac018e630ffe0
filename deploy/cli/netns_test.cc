#include "deploy/cli/netns_test.h"

#include "deploy/cli/process_runner.h"
#include "deploy/cli/run_command.h"
#include "run/scenario.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hilnet {

namespace fs = std::filesystem;

namespace {

// The three hosts for as long as the test runs; deleted on every way out.
class Hosts {
 public:
  explicit Hosts(std::string prefix) : prefix_(std::move(prefix)) {
    if (script("up") != 0) {
      throw std::runtime_error("deploy/netns/hosts.sh up " + prefix_ + " failed (needs CAP_NET_ADMIN: run it as ./hilnet netns-test)");
    }
  }
  ~Hosts() { (void)script("down"); }
  Hosts(const Hosts&) = delete;
  Hosts& operator=(const Hosts&) = delete;
  std::string ns(const std::string& host) const { return prefix_ + "_" + host; }

 private:
  int script(const std::string& action) const {
    return run_program({"bash", source_dir() + "/deploy/netns/hosts.sh", action, prefix_},
                       fs::temp_directory_path() / ("hilnet_hosts_" + prefix_ + ".log"), 60.0);
  }
  std::string prefix_;
};

nlohmann::json side(const nlohmann::json& run) {
  return {{"latency_us", run["latency_us"]},
          {"deadline_miss_rate", run["deadline_miss_rate"]},
          {"emulator_paused_s", run.value("emulator_paused_s", 0.0)},
          {"watchdog_trips", run["watchdog_trips"]},
          {"contact", run["contact"]},
          {"swaps", run.value("swaps", nlohmann::json(nullptr))},
          {"failover_takeover_samples", run.value("failover_takeover_samples", nlohmann::json(nullptr))}};
}

bool swaps_ok(const nlohmann::json& run) {
  return run.contains("swaps") && run["swaps"]["missed"] == 0 && run["swaps"]["scheduled"].get<uint64_t>() > 0;
}

}  // namespace

nlohmann::json run_netns_test(const NetnsTestOptions& o) {
  const std::string scenario = o.scenario.empty() ? source_dir() + "/deploy/scenarios/bearing_netns.yaml" : o.scenario;
  const Scenario s = load_scenario(scenario, o.overrides);  // fails before any namespace exists
  if (s.hosts.empty() || s.isolate_controller_at_s < 0) {
    throw ConfigError(scenario + ": a netns test needs hosts: and faults.isolate_controller_at_s");
  }
  fs::create_directories(o.out_dir);
  const std::string out = fs::canonical(o.out_dir).string();

  nlohmann::json veth, loopback;
  {
    const Hosts hosts("hn" + std::to_string(::getpid()));
    std::vector<std::string> sets = o.overrides;
    sets.push_back("hosts.plant.netns=" + hosts.ns("plant"));
    sets.push_back("hosts." + s.controllers.at(0).name + ".netns=" + hosts.ns("ctrl"));
    sets.push_back("hosts." + s.controllers.at(1).name + ".netns=" + hosts.ns("standby"));
    std::fprintf(stderr, "hilnet netns-test: 1/2 across three hosts (veth, %s discovery)\n", s.discovery.c_str());
    veth = run_scenario({.scenario_path = scenario, .overrides = sets, .out_dir = out + "/veth", .quiet = true});
  }
  // One host: loopback with the default profile, a kill in place of the cut.
  std::vector<std::string> sets = o.overrides;
  sets.insert(sets.end(), {"hosts={}", "dds.discovery=loopback", "faults.isolate_controller_at_s=-1",
                           "faults.kill_controller_at_s=" + std::to_string(s.isolate_controller_at_s)});
  std::fprintf(stderr, "hilnet netns-test: 2/2 on one host (loopback)\n");
  for (int attempt = 1;; ++attempt) {
    try {
      loopback = run_scenario({.scenario_path = scenario, .overrides = sets, .out_dir = out + "/loopback", .quiet = true});
      break;
    } catch (const std::runtime_error& e) {
      // A SIGKILLed Fast DDS 2.9 process can die holding a shared-memory
      // mutex, and the plant then aborts (docs/architecture.md); run again.
      const bool shm_mutex = std::string(e.what()).find("Interprocess mutex timeout") != std::string::npos;
      if (!shm_mutex || attempt == 3) throw;
      std::fprintf(stderr, "hilnet netns-test: loopback run lost to a shared-memory mutex the killed controller held; again\n");
    }
  }

  nlohmann::json j = {
      {"scenario", s.name},
      {"discovery", s.discovery},
      {"latency_us", {{"veth", veth["latency_us"]}, {"loopback", loopback["latency_us"]}}},
      {"swap_ok", swaps_ok(veth)},
      {"failover_takeover_samples",
       {{"veth", veth.value("failover_takeover_samples", nlohmann::json(nullptr))},
        {"loopback", loopback.value("failover_takeover_samples", nlohmann::json(nullptr))}}},
      {"contact", veth["contact"].get<bool>()},
      {"veth", side(veth)},
      {"loopback", side(loopback)},
      {"runs", {{"veth", out + "/veth"}, {"loopback", out + "/loopback"}}},
  };
  std::ofstream(out + "/summary.json") << j.dump(2) << "\n";
  return j;
}

std::string human_netns_summary(const nlohmann::json& j, const std::string& out_dir) {
  auto num = [](const nlohmann::json& v) {
    if (v.is_null()) return std::string("n/a");
    std::ostringstream os;
    os.precision(4);
    os << v.get<double>();
    return os.str();
  };
  std::ostringstream os;
  os << "netns test (" << j["discovery"].get<std::string>() << ")\n";
  for (const char* k : {"veth", "loopback"}) {
    const auto& l = j["latency_us"][k];
    const auto& r = j[k];
    os << "  " << k << (std::string(k) == "veth" ? "      " : "  ") << "latency p50 " << num(l["p50"]) << " us, p99 "
       << num(l["p99"]) << " us; misses " << num(r["deadline_miss_rate"]) << "; takeover "
       << num(j["failover_takeover_samples"][k]) << " samples; contact " << (r["contact"].get<bool>() ? "yes" : "no")
       << "\n";
  }
  os << "  swaps        " << (j["swap_ok"].get<bool>() ? "ok" : "MISSED") << "\n"
     << "  outputs      " << out_dir << "/summary.json, " << out_dir << "/{veth,loopback}/\n";
  return os.str();
}

}  // namespace hilnet
