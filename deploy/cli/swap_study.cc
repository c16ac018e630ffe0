#include "deploy/cli/swap_study.h"

#include "analysis/samples_table.h"
#include "common/config_node.h"
#include "common/yaml_json.h"
#include "deploy/cli/plots.h"
#include "deploy/cli/run_command.h"
#include "deploy/cli/study_header.h"
#include "run/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hilnet {

namespace fs = std::filesystem;

namespace {

struct SwapStudy {
  std::string name;
  std::string base;
  double window_s = 0.05;  // the swap transient is measured over this long after the swap
};

SwapStudy load_swap_study(const std::string& path) {
  const nlohmann::json tree = load_yaml_file(path);
  ConfigNode n(&tree, path, "");
  SwapStudy s;
  const StudyHeader h = read_study_header(n, path, "swap");
  s.name = h.name;
  s.base = h.base;
  s.window_s = n.number("window_s", s.window_s, 1e-3, 10);
  n.finish();
  return s;
}

struct Variant {
  const char* label;
  std::vector<std::string> sets;
};

// Two references: the first controller in control throughout (no_swap_old)
// and the one swapped to in control throughout (no_swap_new).
// swap_transient_m is the largest deviation from no_swap_old over the window
// (the measure). Between two controllers that track the 40 Hz sine
// alike (a new instance of the same law) it is the swap's own transient.
// Between two that track it with different phase, the run must move from one
// trajectory to the other: the gap between them (trajectory_gap_m) is then in
// it, and the excursion beyond both trajectories is the transient's part.
std::vector<Variant> variants(const Scenario& base, const std::vector<std::string>& overrides) {
  const std::string to = base.swaps.front().target;
  const auto slot = std::find_if(base.controllers.begin(), base.controllers.end(), [&](const auto& c) { return c.name == to; });
  std::vector<Variant> v = {{"no_swap_old", {"swaps=[]", "extra_controllers=[]"}},
                            {"no_swap_new", {"controller=" + slot->settings.file, "swaps=[]", "extra_controllers=[]"}},
                            {"bumpless", {}},
                            {"without_bumpless", {"extra_controllers.0.bumpless=false"}}};
  for (auto& x : v) x.sets.insert(x.sets.begin(), overrides.begin(), overrides.end());
  return v;
}

// Over [from, to], of the target's true position x: the largest |x - x_old|,
// |x - x_new|, and distance outside the band between x_old and x_new.
struct Deviations {
  double from_old_m = 0, from_new_m = 0, beyond_both_m = 0, gap_m = 0;
};
Deviations deviations(const SamplesTable& run, const SamplesTable& old_run, const SamplesTable& new_run, double from_s,
                      double to_s) {
  const auto& t = run.column("t_s");
  const auto& x = run.column("true_position_m");
  const auto& xo = old_run.column("true_position_m");
  const auto& xn = new_run.column("true_position_m");
  Deviations d;
  for (std::size_t i = 0; i < std::min({run.rows(), old_run.rows(), new_run.rows()}); ++i) {
    if (t[i] < from_s || t[i] > to_s) continue;
    d.from_old_m = std::max(d.from_old_m, std::fabs(x[i] - xo[i]));
    d.from_new_m = std::max(d.from_new_m, std::fabs(x[i] - xn[i]));
    d.beyond_both_m = std::max({d.beyond_both_m, std::min(xo[i], xn[i]) - x[i], x[i] - std::max(xo[i], xn[i])});
    d.gap_m = std::max(d.gap_m, std::fabs(xo[i] - xn[i]));
  }
  return d;
}

void swap_plot(const std::string& out, const std::vector<std::string>& labels, double at_s, double window_s) {
  std::ofstream gp(out + "/swap_transient.gp");
  gp << "set datafile separator ','\nset terminal pngcairo size 900,600 font 'Sans,10'\nset grid\n"
     << "set output 'swap_transient.png'\nset key noenhanced\n"
     << "set title 'Deviation from the run with the new controller in control throughout' noenhanced\n"
     << "set xlabel 'time after the swap [ms]'\nset ylabel 'true position - no-swap run [um]'\n"
     << "set xrange [-10:" << 2e3 * window_s << "]\nplot ";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    gp << (i ? ", " : "") << gnuplot_text("deviation_" + labels[i] + ".csv") << " every ::1 using (($1-" << at_s
       << ")*1e3):($2*1e6) with lines title " << gnuplot_text(labels[i]);
  }
  gp << "\n";
  gp.close();
  run_gnuplot(out + "/swap_transient.gp", out + "/swap_plot.log");
}

// A tuning instead of a swap: the old parameters throughout (no_tune), the new
// ones throughout, and the tuning at its sample. What the new parameters
// imply is the move from the one run to the other; a transient beyond that
// is the excursion beyond both.
std::vector<Variant> tuning_variants(const Scenario& base, const std::vector<std::string>& overrides) {
  std::vector<Variant> v = {{"no_tune", {"tunings=[]"}}, {"new_parameters_throughout", {"tunings=[]"}}, {"tuned", {}}};
  std::istringstream words(base.tunings.front().args);
  for (std::string word; words >> word;) v[1].sets.push_back("controller_params." + word);
  for (auto& x : v) x.sets.insert(x.sets.begin(), overrides.begin(), overrides.end());
  return v;
}

bool is_tuning_study(const Scenario& base) { return base.swaps.empty() && !base.tunings.empty(); }

std::vector<Variant> study_variants(const std::string& base_path, const Scenario& base,
                                    const std::vector<std::string>& overrides) {
  if (is_tuning_study(base)) {
    if (base.tunings.size() != 1 || base.tunings.front().target != base.controllers.front().name) {
      throw ConfigError(base_path + ": tunings: a tuning study needs exactly one tuning, of the first controller");
    }
    return tuning_variants(base, overrides);
  }
  if (base.swaps.size() != 1) throw ConfigError(base_path + ": swaps: a swap study needs exactly one swap");
  return variants(base, overrides);
}

// The tuned run: how far it strays, and when the new parameters took effect.
nlohmann::json tuning_metrics(const std::vector<SamplesTable>& tables, const std::string& run_dir, uint64_t at_seq,
                              double at_s, double window_s) {
  const Deviations d = deviations(tables[2], tables[0], tables[1], at_s, at_s + window_s);
  std::ifstream in(run_dir + "/controller_stats.json");
  const nlohmann::json stats = in ? nlohmann::json::parse(in) : nlohmann::json::object();
  const double switched = stats.value("parameters_switched_at_seq", -1.0);
  return {{"deviation_from_no_tune_m", d.from_old_m},
          {"deviation_from_new_parameters_throughout_m", d.from_new_m},
          {"excursion_beyond_both_m", d.beyond_both_m},
          {"trajectory_gap_m", d.gap_m},
          {"requested_at_seq", at_seq},
          {"switched_at_seq", switched < 0 ? nlohmann::json(nullptr) : nlohmann::json(switched)},
          {"samples_late", switched < 0 ? nlohmann::json(nullptr) : nlohmann::json(switched - static_cast<double>(at_seq))}};
}

}  // namespace

std::size_t check_swap_study(const std::string& path, const std::vector<std::string>& overrides) {
  const SwapStudy st = load_swap_study(path);
  const Scenario base = load_scenario(st.base, overrides);
  const auto all = study_variants(st.base, base, overrides);
  for (const auto& v : all) load_scenario(st.base, v.sets);
  return all.size();
}

nlohmann::json run_swap_study(const std::string& path, const std::vector<std::string>& overrides,
                              const std::string& out_dir) {
  check_swap_study(path, overrides);
  const SwapStudy st = load_swap_study(path);
  const Scenario base = load_scenario(st.base, overrides);
  const bool tuning = is_tuning_study(base);
  const uint64_t at_seq = tuning ? base.tunings.front().at_seq : base.swaps.front().at_seq;
  const double at_s = static_cast<double>(at_seq) / base.sample_rate_hz;
  fs::create_directories(out_dir + "/runs");
  const std::string out = fs::canonical(out_dir).string();
  std::vector<SamplesTable> tables;
  nlohmann::json runs = nlohmann::json::object();
  std::size_t done = 0;
  const auto all = study_variants(st.base, base, overrides);
  for (const auto& v : all) {
    std::fprintf(stderr, "\rhilnet study %s: run %zu/%zu %-30s", st.name.c_str(), ++done, all.size(), v.label);
    const std::string dir = out + "/runs/" + v.label;
    const nlohmann::json s = run_scenario({.scenario_path = st.base, .overrides = v.sets, .out_dir = dir, .quiet = true});
    tables.push_back(read_samples_csv(dir + "/samples.csv"));
    runs[v.label] = {{"run", "runs/" + std::string(v.label)},
                     {"takeovers", s["takeovers"]},
                     {"contact", s["contact"]},
                     {"watchdog_trips", s["watchdog_trips"]},
                     {"mode", s["mode"]}};
  }
  std::fprintf(stderr, "\n");
  if (tuning) {
    const nlohmann::json j = {{"study", "tuning"}, {"scenario", st.name}, {"tuned_at_s", at_s}, {"window_s", st.window_s},
                              {"set", base.tunings.front().args},
                              {"metrics", {{"tuned", tuning_metrics(tables, out + "/runs/tuned", at_seq, at_s, st.window_s)}}},
                              {"runs", runs}};
    std::ofstream(out + "/summary.json") << j.dump(2) << "\n";
    return j;
  }
  nlohmann::json metrics = nlohmann::json::object();
  std::vector<std::string> labels;
  for (std::size_t i = 2; i < all.size(); ++i) {
    const std::string label = all[i].label;
    labels.push_back(label);
    const auto& takeovers = runs[label]["takeovers"];
    const Deviations d = deviations(tables[i], tables[0], tables[1], at_s, at_s + st.window_s);
    metrics[label] = {{"swap_transient_m", d.from_old_m},
                      {"deviation_from_no_swap_new_m", d.from_new_m},
                      {"excursion_beyond_both_m", d.beyond_both_m},
                      {"trajectory_gap_m", d.gap_m},
                      {"takeover_samples", takeovers.empty() ? nlohmann::json(nullptr) : takeovers[0]["samples"]},
                      {"takeovers", takeovers.size()}};
    std::ofstream csv(out + "/deviation_" + label + ".csv");
    csv << "t_s,deviation_m\n";
    const auto& t = tables[i].column("t_s");
    for (std::size_t k = 0; k < std::min(tables[i].rows(), tables[1].rows()); ++k) {
      if (t[k] < at_s - 0.01 || t[k] > at_s + 2 * st.window_s) continue;
      csv << t[k] << "," << tables[i].column("true_position_m")[k] - tables[1].column("true_position_m")[k] << "\n";
    }
  }
  swap_plot(out, labels, at_s, st.window_s);
  const nlohmann::json j = {{"study", "swap"}, {"scenario", st.name},  {"swap_at_s", at_s},
                            {"window_s", st.window_s}, {"metrics", metrics}, {"runs", runs},
                            {"plots", {"swap_transient.png"}}};
  std::ofstream(out + "/summary.json") << j.dump(2) << "\n";
  return j;
}

}  // namespace hilnet
