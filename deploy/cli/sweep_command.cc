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

SweepPlan plan_sweep(const SweepOptions& o) {
  SweepPlan plan;
  plan.scenario_path = fs::absolute(o.scenario_path).string();
  for (const auto& p : o.params) plan.params.push_back(parse_sweep_param(p));
  if (plan.params.empty()) throw ConfigError("hilnet sweep: give at least one --param KEY=START:STEP:STOP");
  // The grid, last parameter fastest.
  plan.grid = {{}};
  for (const auto& p : plan.params) {
    std::vector<std::vector<double>> next;
    for (const auto& row : plan.grid) {
      for (double v : p.values) {
        next.push_back(row);
        next.back().push_back(v);
      }
    }
    plan.grid = next;
  }
  if (plan.grid.size() > kMaxSweepPoints) {
    throw ConfigError("hilnet sweep: " + std::to_string(plan.grid.size()) + " points; at most " +
                      std::to_string(kMaxSweepPoints) + " (runs/0000 to runs/9999)");
  }
  // Every run is validated before any starts: a bad key or value fails here.
  plan.sets.resize(plan.grid.size());
  for (std::size_t r = 0; r < plan.grid.size(); ++r) {
    plan.sets[r] = o.overrides;
    for (std::size_t i = 0; i < plan.params.size(); ++i) {
      plan.sets[r].push_back(plan.params[i].key + "=" + param_value_text(plan.grid[r][i]));
    }
    plan.mode = load_scenario(o.scenario_path, plan.sets[r]).mode;
    char dir[32];
    std::snprintf(dir, sizeof dir, "runs/%04zu", r);
    plan.run_dirs.emplace_back(dir);
  }
  plan.plot = o.plot;
  plan.outputs = o.outputs;
  return plan;
}

nlohmann::json plan_json(const SweepPlan& p) {
  nlohmann::json params = nlohmann::json::array();
  for (const auto& q : p.params) params.push_back({{"key", q.key}, {"values", q.values}});
  return {{"scenario", p.scenario_path}, {"params", params}, {"grid", p.grid}, {"sets", p.sets},
          {"run_dirs", p.run_dirs}, {"plot", p.plot}, {"outputs", to_string(p.outputs)}, {"mode", to_string(p.mode)}};
}

SweepPlan read_sweep_plan(const std::string& dir) {
  const std::string path = dir + "/sweep_plan.json";
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open (hilnet sweep --array writes it)");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  SweepPlan p;
  try {
    p.scenario_path = j.at("scenario").get<std::string>();
    for (const auto& q : j.at("params")) p.params.push_back({q.at("key").get<std::string>(), q.at("values").get<std::vector<double>>()});
    p.grid = j.at("grid").get<std::vector<std::vector<double>>>();
    p.sets = j.at("sets").get<std::vector<std::vector<std::string>>>();
    p.run_dirs = j.at("run_dirs").get<std::vector<std::string>>();
    p.plot = j.at("plot").get<std::vector<std::string>>();
    p.outputs = parse_run_outputs(j.at("outputs").get<std::string>());
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path + ": not a sweep plan (" + e.what() + ")");
  }
  if (p.params.empty() || p.grid.size() > kMaxSweepPoints || p.grid.size() != p.sets.size() ||
      p.grid.size() != p.run_dirs.size()) {
    throw ConfigError(path + ": grid, sets and run_dirs differ in length");
  }
  for (const auto& row : p.grid) {
    if (row.size() != p.params.size()) throw ConfigError(path + ": a grid row has " + std::to_string(row.size()) + " values for " + std::to_string(p.params.size()) + " parameters");
  }
  for (const auto& d : p.run_dirs) {
    // Gathered from inside DIR only.
    if (d.size() != 9 || d.rfind("runs/", 0) != 0 || d.find_first_not_of("0123456789", 5) != std::string::npos) {
      throw ConfigError(path + ": run_dir '" + d + "' is not runs/NNNN");
    }
  }
  return p;
}

nlohmann::json run_sweep(const SweepOptions& o) {
  const SweepPlan plan = plan_sweep(o);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  // A run over DDS keeps two processes busy; one in process, one.
  const std::size_t jobs = o.jobs > 0 ? static_cast<std::size_t>(o.jobs)
                                      : std::max(1u, plan.mode == RunMode::kInprocess ? cores : cores / 2);
  fs::create_directories(o.out_dir);
  std::ofstream(o.out_dir + "/sweep_plan.json") << plan_json(plan).dump(2) << "\n";

  const std::size_t n = plan.grid.size();
  std::vector<nlohmann::json> summaries(n);
  std::vector<std::string> errors(n);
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
        if (next == n) return;
        r = next++;
      }
      try {
        summaries[r] = run_child(plan.scenario_path, plan.sets[r], o.out_dir + "/" + plan.run_dirs[r], plan.outputs);
      } catch (const std::exception& e) {
        errors[r] = e.what();
      }
      std::lock_guard<std::mutex> g(lock);
      progress(++done, n, elapsed());
    }
  };
  progress(0, n, 0.0);
  std::vector<std::thread> threads;
  for (std::size_t j = 0; j < std::min(jobs, n); ++j) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  return write_sweep_results(plan, o.out_dir, summaries, errors, {{"jobs", jobs}, {"elapsed_s", elapsed()}});
}

nlohmann::json gather_sweep(const std::string& dir) {
  const SweepPlan plan = read_sweep_plan(dir);
  std::vector<nlohmann::json> summaries(plan.grid.size());
  std::vector<std::string> errors(plan.grid.size());
  for (std::size_t r = 0; r < plan.grid.size(); ++r) {
    const std::string path = dir + "/" + plan.run_dirs[r] + "/summary.json";
    std::ifstream in(path);
    if (!in) {
      errors[r] = path + ": missing (the point did not run, or failed: see " + plan.run_dirs[r] + "/hilnet_run.log)";
      continue;
    }
    summaries[r] = nlohmann::json::parse(in, nullptr, false);
    if (!summaries[r].is_object()) errors[r] = path + ": not JSON";
  }
  return write_sweep_results(plan, dir, summaries, errors, {{"gathered", true}});
}

namespace {
// A name that may go into a gnuplot script, a file name and a CSV header as
// it is: a gathered sweep's files came from elsewhere (other hosts).
bool plain_key(const std::string& k) {
  return !k.empty() && k.size() <= 200 &&
         k.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.") == std::string::npos;
}
}  // namespace

nlohmann::json write_sweep_results(const SweepPlan& plan, const std::string& out_dir,
                                   const std::vector<nlohmann::json>& summaries, const std::vector<std::string>& errors,
                                   const nlohmann::json& extra) {
  const auto& params = plan.params;
  const auto& grid = plan.grid;
  for (const auto& p : params) {
    if (!plain_key(p.key)) throw ConfigError("sweep parameter '" + p.key + "': a key is letters, digits, '_' and '.'");
  }
  // sweep.csv: the parameters, then the union of every run's scalars.
  std::vector<std::string> columns;
  std::set<std::string> seen;
  std::vector<std::map<std::string, nlohmann::json>> rows(grid.size());
  for (std::size_t r = 0; r < grid.size(); ++r) {
    if (!errors[r].empty()) continue;
    for (const auto& [k, v] : scalar_fields(summaries[r])) {
      if (!plain_key(k)) continue;  // not a field hilnet writes
      rows[r][k] = v;
      if (seen.insert(k).second) columns.push_back(k);
    }
  }
  std::ofstream csv(out_dir + "/sweep.csv");
  for (const auto& p : params) csv << p.key << ",";
  csv << "run_dir,error";
  for (const auto& c : columns) csv << "," << c;
  csv << "\n";
  nlohmann::json runs = nlohmann::json::array();
  for (std::size_t r = 0; r < grid.size(); ++r) {
    const std::string& dir = plan.run_dirs[r];
    nlohmann::json pj = nlohmann::json::object();
    for (std::size_t i = 0; i < params.size(); ++i) {
      csv << param_value_text(grid[r][i]) << ",";
      pj[params[i].key] = grid[r][i];
    }
    std::string err = errors[r];
    for (char& ch : err) ch = ch == '\n' || ch == ',' ? ' ' : ch;
    csv << dir << "," << err;
    for (const auto& c : columns) csv << "," << (rows[r].count(c) ? cell(rows[r].at(c)) : "");
    csv << "\n";
    runs.push_back({{"params", pj}, {"run_dir", dir}, {"error", errors[r].empty() ? nlohmann::json(nullptr) : nlohmann::json(errors[r])}});
  }
  csv.close();

  // Plots of the chosen metrics against the first parameter, a line per value of the second.
  std::vector<std::string> plotted = plan.plot;
  if (plotted.empty()) {
    for (const auto& c : columns) {
      if (c.rfind("metrics.", 0) == 0) plotted.push_back(c);
    }
  }
  // A metric no run gave a number for (null where the study does not produce
  // it) has nothing to draw: it is listed, not plotted as an empty image.
  auto has_a_number = [&](const std::string& metric) {
    return std::any_of(rows.begin(), rows.end(), [&](const auto& row) {
      const auto v = row.find(metric);
      return v != row.end() && (v->second.is_number() || v->second.is_boolean());
    });
  };
  nlohmann::json plots = nlohmann::json::array(), not_plotted = nlohmann::json::array();
  for (const auto& metric : plotted) {
    const auto it = std::find(columns.begin(), columns.end(), metric);
    if (it == columns.end()) throw ConfigError("--plot " + metric + ": no run reports it (see sweep.csv's header)");
    if (!has_a_number(metric)) {
      not_plotted.push_back(metric);
      continue;
    }
    const std::size_t col = params.size() + 2 + static_cast<std::size_t>(it - columns.begin()) + 1;
    std::string name = metric;
    for (char& ch : name) ch = ch == '.' ? '_' : ch;
    const std::string gp_path = out_dir + "/sweep_" + name + ".gp";
    std::ofstream gp(gp_path);
    // noenhanced: metric names as written (an underscore is not a subscript).
    gp << "set terminal pngcairo size 800,500 noenhanced\nset output " << gnuplot_text("sweep_" + name + ".png") << "\n"
       << "set datafile separator ','\nset grid\nset key outside right\n"
       << "set format x '%g'\nset format y '%g'\n"  // 2e-05, not 0.000020 run into its neighbour
       << "set xlabel " << gnuplot_text(params[0].key) << "\nset ylabel " << gnuplot_text(metric) << "\n"
       << "set title " << gnuplot_text(metric + " against " + params[0].key) << "\n";
    if (params.size() == 1) {
      gp << "plot 'sweep.csv' every ::1 using 1:" << col << " with linespoints pt 7 notitle\n";
    } else {
      gp << "plot ";
      for (std::size_t j = 0; j < params[1].values.size(); ++j) {
        const std::string value = param_value_text(params[1].values[j]);
        gp << (j ? ", " : "") << "'sweep.csv' every ::1 using 1:($2==" << value << " ? $" << col
           << " : 1/0) with linespoints pt 7 title " << gnuplot_text(params[1].key + "=" + value);
      }
      gp << "\n";
    }
    gp.close();
    if (run_gnuplot(gp_path, out_dir + "/sweep_plots.log")) plots.push_back("sweep_" + name + ".png");
  }
  nlohmann::json out = {{"scenario", plan.scenario_path}, {"runs", runs},
                        {"failed_runs", std::count_if(errors.begin(), errors.end(), [](const auto& e) { return !e.empty(); })},
                        {"plots", plots}, {"metrics_without_values", not_plotted}};
  out.update(extra);
  std::ofstream(out_dir + "/sweep.json") << out.dump(2) << "\n";
  return out;
}

}  // namespace hilnet
