#include "deploy/cli/failover_study.h"

#include "common/config_node.h"
#include "common/percentile.h"
#include "common/yaml_json.h"
#include "deploy/cli/plots.h"
#include "deploy/cli/run_command.h"
#include "deploy/cli/study_header.h"
#include "run/scenario.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace hilnet {

namespace fs = std::filesystem;

namespace {

struct FailoverStudy {
  std::string name;
  std::string base;
  int kills = 20;
};

FailoverStudy load_failover_study(const std::string& path) {
  const nlohmann::json tree = load_yaml_file(path);
  ConfigNode n(&tree, path, "");
  FailoverStudy s;
  const StudyHeader h = read_study_header(n, path, "failover");
  s.name = h.name;
  s.base = h.base;
  s.kills = static_cast<int>(n.integer("kills", s.kills, 1, 1000));
  n.finish();
  return s;
}

void failover_plot(const std::string& out) {
  std::ofstream gp(out + "/failover.gp");
  gp << "set datafile separator ','\nset terminal pngcairo size 900,500 font 'Sans,10'\nset grid\n"
     << "set output 'failover.png'\nset title 'Takeover after killing the active controller' noenhanced\n"
     << "set xlabel 'kill'\nset ylabel 'samples without a fresh command'\nset style fill solid 0.5\nset boxwidth 0.7\n"
     << "plot 'failover.csv' every ::1 using 1:3 with boxes title 'takeover samples'\n";
  gp.close();
  run_gnuplot(out + "/failover.gp", out + "/failover_plot.log");
}

}  // namespace

std::size_t check_failover_study(const std::string& path, const std::vector<std::string>& overrides) {
  const FailoverStudy st = load_failover_study(path);
  const Scenario base = load_scenario(st.base, overrides);
  if (base.kill_controller_at_s < 0) throw ConfigError(st.base + ": faults.kill_controller_at_s: a failover study kills the active controller");
  if (base.controllers.size() < 2) throw ConfigError(st.base + ": extra_controllers: a failover study needs a standby");
  return static_cast<std::size_t>(st.kills);
}

nlohmann::json run_failover_study(const std::string& path, const std::vector<std::string>& overrides,
                                  const std::string& out_dir) {
  check_failover_study(path, overrides);
  const FailoverStudy st = load_failover_study(path);
  fs::create_directories(out_dir + "/runs");
  const std::string out = fs::canonical(out_dir).string();
  std::ofstream csv(out + "/failover.csv");
  csv << "kill,killed_at_s,takeover_samples,contact,watchdog_trips,spurious_handovers\n";
  std::vector<double> samples;
  int contacts = 0, trips = 0, lost = 0, missed = 0, lost_to_stalls = 0;
  for (int k = 1; k <= st.kills; ++k) {
    std::fprintf(stderr, "\rhilnet study %s: kill %d/%d", st.name.c_str(), k, st.kills);
    const std::string dir = out + "/runs/kill_" + std::to_string(k);
    nlohmann::json s;
    try {
      s = run_scenario({.scenario_path = st.base, .overrides = overrides, .out_dir = dir, .quiet = true});
    } catch (const std::exception& e) {
      // A SIGKILLed Fast DDS process can leave a shared-memory mutex locked and
      // abort its peer; counted, and the kill is run again.
      ++lost;
      std::fprintf(stderr, "\nhilnet study %s: kill %d lost (%s); again\n", st.name.c_str(), k, e.what());
      if (lost > st.kills) throw;
      --k;
      continue;
    }
    // The watchdog tripped before the kill and the stall detector proves the
    // host took the CPU (this VM takes it away for up to 100 ms at a time):
    // that run says nothing about failing over; counted, and the kill is run
    // again. A trip before the kill that is not proven the host's stays in
    // the record.
    const double trip_s = s["watchdog_trip_s"].get<double>();
    const bool host_trip = s.contains("stalls") && s["stalls"]["trips_by_cause"].value("host", 0) > 0;
    if (host_trip && trip_s >= 0 && trip_s < s["killed_controller_at_s"].get<double>() - 0.005) {
      ++lost_to_stalls;
      std::fprintf(stderr, "\nhilnet study %s: kill %d lost (watchdog at %.3f s, before the kill, a host stall); again\n", st.name.c_str(), k,
                   trip_s);
      if (lost_to_stalls > st.kills) throw std::runtime_error("more runs lost to host stalls than kills asked for");
      --k;
      continue;
    }
    const double n = s["failover_takeover_samples"].is_null() ? -1.0 : s["failover_takeover_samples"].get<double>();
    if (n < 0) ++missed;
    else samples.push_back(n);
    const bool contact = s["contact"].get<bool>();
    contacts += contact ? 1 : 0;
    trips += s["watchdog_trips"].get<int>();
    const double killed = s["killed_controller_at_s"].get<double>();
    int spurious = 0;  // hand-overs before the kill: host stalls of the active controller
    for (const nlohmann::json& t : s["takeovers"]) spurious += t["t_s"].get<double>() < killed - 0.005 && t["to_id"] != 1 ? 1 : 0;
    csv << k << "," << s["killed_controller_at_s"].get<double>() << "," << n << "," << contact << ","
        << s["watchdog_trips"].get<int>() << "," << spurious << "\n";
  }
  csv.close();
  std::fprintf(stderr, "\n");
  std::sort(samples.begin(), samples.end());
  auto pct = [&](double p) -> nlohmann::json {
    if (samples.empty()) return nullptr;
    return samples[nearest_rank_index(p, samples.size())];
  };
  failover_plot(out);
  const nlohmann::json j = {{"study", "failover"},
                            {"scenario", st.name},
                            {"kills", st.kills},
                            {"metrics",
                             {{"takeover_samples_p50", pct(0.5)},
                              {"takeover_samples_max", pct(1.0)},
                              {"kills_without_takeover", missed},
                              {"contacts", contacts},
                              {"watchdog_trips", trips},
                              {"runs_lost_to_shm_mutex", lost},
                              {"runs_lost_to_host_stalls_before_the_kill", lost_to_stalls}}},
                            {"plots", {"failover.png"}}};
  std::ofstream(out + "/summary.json") << j.dump(2) << "\n";
  return j;
}

}  // namespace hilnet
