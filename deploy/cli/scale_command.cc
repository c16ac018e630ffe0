#include "deploy/cli/scale_command.h"

#include "common/percentile.h"
#include "deploy/cli/plots.h"
#include "deploy/cli/sweep_command.h"
#include "run/scenario.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

namespace hilnet {

namespace fs = std::filesystem;

namespace {

struct LoopSet {
  int n = 0;
  double miss_rate_mean = 0.0, miss_rate_worst = 0.0;
  double latency_p50_us = 0.0;  // the median of the loops' medians
  double latency_p99_us = 0.0;  // the worst loop's 99th percentile
  int watchdog_trips = 0, contacts = 0, failed_runs = 0;
  bool broken = false;
};

LoopSet run_loops(const ScaleOptions& o, int n, const std::string& dir) {
  std::vector<nlohmann::json> summaries(static_cast<std::size_t>(n));
  std::vector<std::string> errors(static_cast<std::size_t>(n));
  std::vector<std::thread> threads;
  for (int i = 0; i < n; ++i) {
    threads.emplace_back([&, i] {
      std::vector<std::string> sets = o.overrides;
      // Its own plant instance and DDS domain: loops share only the machine.
      sets.push_back("instance=bearing_" + std::to_string(i));
      sets.push_back("dds.domain_id=" + std::to_string(150 + i));
      try {
        summaries[static_cast<std::size_t>(i)] = run_child(o.scenario_path, sets, dir + "/loop_" + std::to_string(i));
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(i)] = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  LoopSet r;
  r.n = n;
  std::vector<double> p50;
  for (int i = 0; i < n; ++i) {
    const nlohmann::json& s = summaries[static_cast<std::size_t>(i)];
    if (!errors[static_cast<std::size_t>(i)].empty()) {
      std::fprintf(stderr, "\nhilnet scale: N=%d loop %d failed: %s\n", n, i, errors[static_cast<std::size_t>(i)].c_str());
      ++r.failed_runs;
      continue;
    }
    const double miss = s["deadline_miss_rate"].get<double>();
    r.miss_rate_mean += miss / n;
    r.miss_rate_worst = std::max(r.miss_rate_worst, miss);
    if (s["latency_us"]["p50"].is_number()) p50.push_back(s["latency_us"]["p50"].get<double>());
    if (s["latency_us"]["p99"].is_number()) r.latency_p99_us = std::max(r.latency_p99_us, s["latency_us"]["p99"].get<double>());
    r.watchdog_trips += s["watchdog_trips"].get<int>();
    r.contacts += s.value("contact", false) ? 1 : 0;
  }
  if (!p50.empty()) r.latency_p50_us = percentile(p50, 0.5);
  r.broken = r.failed_runs > 0 || r.watchdog_trips > 0 || r.contacts > 0 || r.miss_rate_worst > o.broken_miss_rate;
  return r;
}

void scale_plot(const std::string& out) {
  std::ofstream gp(out + "/scale.gp");
  gp << "set datafile separator ','\nset terminal pngcairo size 900,600 font 'Sans,10'\nset grid\n"
     << "set output 'scale.png'\nset multiplot layout 2,1 title 'N bearing loops on one host' noenhanced\n"
     << "set ylabel 'deadline misses [%]'\nset logscale y\nset key left top\n"
     << "plot 'scale.csv' every ::1 using 1:($3*100+1e-3) with linespoints title 'worst loop', "
     << "'' every ::1 using 1:($2*100+1e-3) with linespoints title 'mean'\nunset logscale y\n"
     << "set xlabel 'loops N'\nset ylabel 'loop latency [us]'\n"
     << "plot 'scale.csv' every ::1 using 1:4 with linespoints title 'p50 (median loop)', "
     << "'' every ::1 using 1:5 with linespoints title 'p99 (worst loop)'\nunset multiplot\n";
  gp.close();
  run_gnuplot(out + "/scale.gp", out + "/scale_plot.log");
}

}  // namespace

nlohmann::json run_scale(const ScaleOptions& o) {
  const Scenario s = load_scenario(o.scenario_path, o.overrides);  // fails before anything starts
  if (s.mode != RunMode::kRealtime) throw ConfigError(o.scenario_path + ": mode: the scale benchmark runs loops in real time");
  fs::create_directories(o.out_dir);
  const std::string out = fs::canonical(o.out_dir).string();
  std::ofstream csv(out + "/scale.csv");
  csv << "loops,miss_rate_mean,miss_rate_worst,latency_p50_us,latency_p99_us,watchdog_trips,contacts,failed_runs,broken\n";
  nlohmann::json rows = nlohmann::json::array();
  int breaks_at = -1;
  for (int n = 1; n <= o.max_loops; ++n) {
    std::fprintf(stderr, "\rhilnet scale: %d loop%s at %.0f Hz ...", n, n == 1 ? "" : "s", s.sample_rate_hz);
    const LoopSet r = run_loops(o, n, out + "/n_" + std::to_string(n));
    csv << r.n << "," << r.miss_rate_mean << "," << r.miss_rate_worst << "," << r.latency_p50_us << "," << r.latency_p99_us
        << "," << r.watchdog_trips << "," << r.contacts << "," << r.failed_runs << "," << (r.broken ? 1 : 0) << "\n";
    csv.flush();
    rows.push_back({{"loops", r.n}, {"miss_rate_mean", r.miss_rate_mean}, {"miss_rate_worst", r.miss_rate_worst},
                    {"latency_p50_us", r.latency_p50_us}, {"latency_p99_us", r.latency_p99_us},
                    {"watchdog_trips", r.watchdog_trips}, {"contacts", r.contacts}, {"failed_runs", r.failed_runs},
                    {"broken", r.broken}});
    if (r.broken) {
      breaks_at = n;
      break;
    }
  }
  std::fprintf(stderr, "\n");
  csv.close();
  scale_plot(out);
  const nlohmann::json j = {{"scenario", o.scenario_path},
                            {"sample_rate_hz", s.sample_rate_hz},
                            {"broken_miss_rate", o.broken_miss_rate},
                            {"breaks_at_loops", breaks_at < 0 ? nlohmann::json(nullptr) : nlohmann::json(breaks_at)},
                            {"cores", std::thread::hardware_concurrency()},
                            {"rows", rows},
                            {"plots", {"scale.png"}}};
  std::ofstream(out + "/scale.json") << j.dump(2) << "\n";
  return j;
}

}  // namespace hilnet
