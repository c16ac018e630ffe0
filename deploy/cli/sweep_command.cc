#include "deploy/cli/sweep_command.h"

#include "common/config_node.h"
#include "deploy/cli/plots.h"
#include "deploy/cli/process_runner.h"
#include "deploy/cli/run_command.h"
#include "run/scenario.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

namespace hilnet {

namespace fs = std::filesystem;

SweepParam parse_sweep_param(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw ConfigError("--param " + text + ": expected KEY=START:STEP:STOP");
  SweepParam p;
  p.key = text.substr(0, eq);
  const std::string range = text.substr(eq + 1);
  auto number = [&](const std::string& v) {
    std::size_t used = 0;
    double d = 0;
    try {
      d = std::stod(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != v.size() || !std::isfinite(d)) throw ConfigError("--param " + text + ": '" + v + "' is not a number");
    return d;
  };
  std::vector<std::string> parts;
  const char sep = range.find(':') != std::string::npos ? ':' : ',';
  std::stringstream ss(range);
  for (std::string part; std::getline(ss, part, sep);) parts.push_back(part);
  if (sep == ':') {
    if (parts.size() != 3) throw ConfigError("--param " + text + ": expected KEY=START:STEP:STOP");
    const double start = number(parts[0]), step = number(parts[1]), stop = number(parts[2]);
    if (!(step > 0) || stop < start) throw ConfigError("--param " + text + ": need STEP > 0 and STOP >= START");
    const auto n = static_cast<long long>(std::floor((stop - start) / step + 1e-9));
    if (n > 10000) throw ConfigError("--param " + text + ": more than 10000 values");
    for (long long i = 0; i <= n; ++i) p.values.push_back(start + static_cast<double>(i) * step);
  } else {
    for (const auto& v : parts) p.values.push_back(number(v));
  }
  if (p.values.empty()) throw ConfigError("--param " + text + ": no values");
  return p;
}

nlohmann::json run_child(const std::string& scenario_path, const std::vector<std::string>& sets, const std::string& out_dir,
                         RunOutputs outputs) {
  fs::create_directories(out_dir);
  std::vector<std::string> argv{binary_dir() + "/hilnet", "run", scenario_path, "--out", out_dir, "--quiet",
                                "--outputs", to_string(outputs)};
  for (const auto& s : sets) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  ChildProcess run("hilnet run", argv, out_dir + "/hilnet_run.log");
  // A child runs its own timeouts (hilnet run gives up on a stuck run); this is the backstop.
  if (!run.wait(3600.0)) throw std::runtime_error("hilnet run " + out_dir + " did not finish within an hour");
  if (run.exit_code() != 0) {
    throw std::runtime_error("hilnet run " + out_dir + " failed (exit " + std::to_string(run.exit_code()) + "):\n" +
                             tail_of_file(out_dir + "/hilnet_run.log", 6));
  }
  std::ifstream in(out_dir + "/summary.json");
  return nlohmann::json::parse(in);
}

std::string param_value_text(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

std::vector<std::pair<std::string, nlohmann::json>> scalar_fields(const nlohmann::json& summary) {
  std::vector<std::pair<std::string, nlohmann::json>> out;
  auto walk = [&](auto&& self, const nlohmann::json& j, const std::string& prefix) -> void {
    for (const auto& [k, v] : j.items()) {
      const std::string name = prefix.empty() ? k : prefix + "." + k;
      if (v.is_object()) self(self, v, name);
      else if (v.is_number() || v.is_boolean() || v.is_null()) out.emplace_back(name, v);
      else if (v.is_string() && name != "plots") out.emplace_back(name, v);
    }
  };
  walk(walk, summary, "");
  return out;
}

namespace {

std::string cell(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_string()) return v.get<std::string>();
  std::ostringstream os;
  os.precision(10);
  os << v.get<double>();
  return os.str();
}

void progress(std::size_t done, std::size_t total, double elapsed_s) {
  const int width = 30;
  const int filled = static_cast<int>(static_cast<double>(width) * static_cast<double>(done) / static_cast<double>(total));
  std::fprintf(stderr, "\rhilnet sweep [%s%s] %zu/%zu runs, %.0f s", std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), done, total, elapsed_s);
  if (done == total) std::fprintf(stderr, "\n");
}

}  // namespace

nlohmann::json run_sweep(const SweepOptions& o) {
  std::vector<SweepParam> params;
  for (const auto& p : o.params) params.push_back(parse_sweep_param(p));
  if (params.empty()) throw ConfigError("hilnet sweep: give at least one --param KEY=START:STEP:STOP");
  // The grid, last parameter fastest.
  std::vector<std::vector<double>> grid{{}};
  for (const auto& p : params) {
    std::vector<std::vector<double>> next;
    for (const auto& row : grid) {
      for (double v : p.values) {
        next.push_back(row);
        next.back().push_back(v);
      }
    }
    grid = next;
  }
  // Every run is validated before any starts: a bad key or value fails here.
  std::vector<std::vector<std::string>> sets(grid.size());
  RunMode mode = RunMode::kRealtime;
  for (std::size_t r = 0; r < grid.size(); ++r) {
    sets[r] = o.overrides;
    for (std::size_t i = 0; i < params.size(); ++i) sets[r].push_back(params[i].key + "=" + param_value_text(grid[r][i]));
    mode = load_scenario(o.scenario_path, sets[r]).mode;
  }
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  // A run over DDS keeps two processes busy; one in process, one.
  const std::size_t jobs = o.jobs > 0 ? static_cast<std::size_t>(o.jobs) : std::max(1u, mode == RunMode::kInprocess ? cores : cores / 2);
  fs::create_directories(o.out_dir);

  std::vector<nlohmann::json> summaries(grid.size());
  std::vector<std::string> errors(grid.size());
  std::size_t next = 0, done = 0;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  // Workers take the next run in turn; each run is a child process.
  std::mutex lock;
  auto worker = [&] {
    while (true) {
      std::size_t r;
      {
        std::lock_guard<std::mutex> g(lock);
        if (next == grid.size()) return;
        r = next++;
      }
      char dir[32];
      std::snprintf(dir, sizeof dir, "runs/%04zu", r);
      try {
        summaries[r] = run_child(o.scenario_path, sets[r], o.out_dir + "/" + dir, o.outputs);
      } catch (const std::exception& e) {
        errors[r] = e.what();
      }
      std::lock_guard<std::mutex> g(lock);
      progress(++done, grid.size(), elapsed());
    }
  };
  progress(0, grid.size(), 0.0);
  std::vector<std::thread> threads;
  for (std::size_t j = 0; j < std::min(jobs, grid.size()); ++j) threads.emplace_back(worker);
  for (auto& t : threads) t.join();

  // sweep.csv: the parameters, then the union of every run's scalars.
  std::vector<std::string> columns;
  std::set<std::string> seen;
  std::vector<std::map<std::string, nlohmann::json>> rows(grid.size());
  for (std::size_t r = 0; r < grid.size(); ++r) {
    if (!errors[r].empty()) continue;
    for (const auto& [k, v] : scalar_fields(summaries[r])) {
      rows[r][k] = v;
      if (seen.insert(k).second) columns.push_back(k);
    }
  }
  std::ofstream csv(o.out_dir + "/sweep.csv");
  for (const auto& p : params) csv << p.key << ",";
  csv << "run_dir,error";
  for (const auto& c : columns) csv << "," << c;
  csv << "\n";
  nlohmann::json runs = nlohmann::json::array();
  for (std::size_t r = 0; r < grid.size(); ++r) {
    char dir[32];
    std::snprintf(dir, sizeof dir, "runs/%04zu", r);
    nlohmann::json pj = nlohmann::json::object();
    for (std::size_t i = 0; i < params.size(); ++i) {
      csv << param_value_text(grid[r][i]) << ",";
      pj[params[i].key] = grid[r][i];
    }
    std::string err = errors[r];
    for (char& ch : err) ch = ch == '\n' || ch == ',' ? ' ' : ch;
    csv << dir << "," << err;
    for (const auto& c : columns) csv << "," << (rows[r].count(c) ? cell(rows[r][c]) : "");
    csv << "\n";
    runs.push_back({{"params", pj}, {"run_dir", dir}, {"error", errors[r].empty() ? nlohmann::json(nullptr) : nlohmann::json(errors[r])}});
  }
  csv.close();

  // Plots of the chosen metrics against the first parameter, a line per value of the second.
  std::vector<std::string> plotted = o.plot;
  if (plotted.empty()) {
    for (const auto& c : columns) {
      if (c.rfind("metrics.", 0) == 0) plotted.push_back(c);
    }
  }
  nlohmann::json plots = nlohmann::json::array();
  for (const auto& metric : plotted) {
    const auto it = std::find(columns.begin(), columns.end(), metric);
    if (it == columns.end()) throw ConfigError("--plot " + metric + ": no run reports it (see sweep.csv's header)");
    const std::size_t col = params.size() + 2 + static_cast<std::size_t>(it - columns.begin()) + 1;
    std::string name = metric;
    for (char& ch : name) ch = ch == '.' ? '_' : ch;
    const std::string gp_path = o.out_dir + "/sweep_" + name + ".gp";
    std::ofstream gp(gp_path);
    gp << "set terminal pngcairo size 800,500\nset output '" << o.out_dir << "/sweep_" << name << ".png'\n"
       << "set datafile separator ','\nset grid\nset key outside right\n"
       << "set xlabel '" << params[0].key << "'\nset ylabel '" << metric << "'\n"
       << "set title '" << metric << " against " << params[0].key << "'\n";
    if (params.size() == 1) {
      gp << "plot '" << o.out_dir << "/sweep.csv' every ::1 using 1:" << col << " with linespoints pt 7 notitle\n";
    } else {
      gp << "plot ";
      for (std::size_t j = 0; j < params[1].values.size(); ++j) {
        gp << (j ? ", " : "") << "'" << o.out_dir << "/sweep.csv' every ::1 using 1:($2==" << param_value_text(params[1].values[j])
           << " ? $" << col << " : 1/0) with linespoints pt 7 title '" << params[1].key << "=" << param_value_text(params[1].values[j]) << "'";
      }
      gp << "\n";
    }
    gp.close();
    if (run_gnuplot(gp_path, o.out_dir + "/sweep_plots.log")) plots.push_back("sweep_" + name + ".png");
  }
  nlohmann::json out = {{"scenario", o.scenario_path}, {"runs", runs}, {"jobs", jobs}, {"elapsed_s", elapsed()},
                        {"failed_runs", std::count_if(errors.begin(), errors.end(), [](const auto& e) { return !e.empty(); })},
                        {"plots", plots}};
  std::ofstream(o.out_dir + "/sweep.json") << out.dump(2) << "\n";
  return out;
}

}  // namespace hilnet
