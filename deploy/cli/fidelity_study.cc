#include "deploy/cli/fidelity_study.h"

#include "analysis/samples_table.h"
#include "analysis/stepper_report.h"
#include "common/config_node.h"
#include "common/reference.h"
#include "common/yaml_json.h"
#include "deploy/cli/plots.h"
#include "deploy/cli/run_command.h"
#include "deploy/cli/study_header.h"
#include "run/scenario.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>
#include <set>
#include <sstream>

namespace hilnet {

namespace fs = std::filesystem;

namespace {

// A thesis figure within this share counts as reproduced.
constexpr double kReproducedWithin = 0.10;

struct FidelityStudy {
  std::string name, base;
  std::vector<std::string> controllers;
  std::map<std::string, double> thesis_rms_m;  // by controller; absent: the thesis has no figure
  std::vector<NamedOverrides> friction_models, windows;
  std::vector<std::string> common;
};

FidelityStudy load_fidelity_study(const std::string& path) {
  const nlohmann::json tree = load_yaml_file(path);
  ConfigNode n(&tree, path, "");
  FidelityStudy s;
  const StudyHeader h = read_study_header(n, path, "fidelity");
  s.name = h.name;
  s.base = h.base;
  const nlohmann::json* controllers = n.raw("controllers");
  if (controllers == nullptr || !controllers->is_array() || controllers->empty()) {
    n.fail("controllers", "expected a non-empty list of controller names");
  }
  for (const auto& c : *controllers) {
    if (!c.is_string()) n.fail("controllers", "expected controller names, got " + c.dump());
    n.check_name("controllers", c.get<std::string>());
    if (std::find(s.controllers.begin(), s.controllers.end(), c.get<std::string>()) != s.controllers.end()) {
      n.fail("controllers", "'" + c.get<std::string>() + "' appears twice");
    }
    s.controllers.push_back(c.get<std::string>());
  }
  ConfigNode thesis = n.child("thesis_rms_m");
  for (const std::string& c : s.controllers) {
    if (thesis.has(c)) s.thesis_rms_m[c] = thesis.number(c, 0, 1e-12, 1);
  }
  thesis.finish();  // a figure for a controller the study does not run is a typo
  // A friction model changes the plant only, a window only where the error is
  // measured: each row's label stays true.
  s.friction_models = read_named_overrides(n, "friction_models");
  for (const NamedOverrides& f : s.friction_models) require_override_keys(n, "friction_models", f, "stepper.");
  s.windows = read_named_overrides(n, "windows");
  for (const NamedOverrides& w : s.windows) require_override_keys(n, "windows", w, "reference.exposure_");
  if (const nlohmann::json* set = n.raw("set"); set != nullptr) {
    s.common = overrides_of(n, "set", *set);
    require_override_keys(n, "set", {"set", s.common}, "", {"controller"});
  }
  n.finish();
  return s;
}

std::vector<std::string> run_overrides(const FidelityStudy& st, const std::string& controller, const NamedOverrides& friction,
                                       const std::vector<std::string>& overrides) {
  std::vector<std::string> sets = st.common;
  sets.push_back("controller=" + controller);
  sets.insert(sets.end(), friction.sets.begin(), friction.sets.end());
  sets.insert(sets.end(), overrides.begin(), overrides.end());
  return sets;
}

std::vector<std::string> with_window(std::vector<std::string> sets, const NamedOverrides& window) {
  sets.insert(sets.end(), window.sets.begin(), window.sets.end());
  return sets;
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

// One panel per controller: exposure RMS against where the window starts
// after the rise, a line per friction model, the thesis's figure and the spec
// as dashed lines.
bool fidelity_plot(const FidelityStudy& st, const std::string& out) {
  std::ofstream gp(out + "/fidelity.gp");
  gp << "set datafile separator ','\nset terminal pngcairo size 1000," << 330 * st.controllers.size()
     << " font 'Sans,10'\nset grid\nset logscale y\nset ylabel 'worst window RMS [nm]'\nset key outside right\n"
     << "set xlabel 'window start after the rise [s]'\nset autoscale xfix\nset output 'fidelity.png'\nset multiplot layout "
     << st.controllers.size() << ",1 title 'Exposure RMS by friction model and window placement' noenhanced\n";
  for (const std::string& c : st.controllers) {
    gp << "set title " << gnuplot_text(c) << " noenhanced\nplot 10 with lines dt 2 lc rgb 'red' title '10 nm spec'";
    if (st.thesis_rms_m.count(c)) gp << ", " << st.thesis_rms_m.at(c) * 1e9 << " with lines dt 3 lc rgb 'black' title 'thesis'";
    // A friction model keeps its colour from panel to panel.
    static const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2"};
    for (std::size_t i = 0; i < st.friction_models.size(); ++i) {
      const std::string model = gnuplot_text(st.friction_models[i].name);
      gp << ", 'fidelity.csv' every ::1 using (strcol(1) eq " << gnuplot_text(c) << " && strcol(2) eq " << model
         << " ? $4 : 1/0):($5*1e9) with linespoints pt 7 ps 0.6 lc rgb '" << kColours[i % 6] << "' title " << model << " noenhanced";
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  gp.close();
  return run_gnuplot(out + "/fidelity.gp", out + "/fidelity_plot.log");
}

// The scenario of one run (and window), a problem in it named after the
// study's entry that made it.
Scenario load_entry(const std::string& path, const FidelityStudy& st, const std::string& entry, const std::vector<std::string>& sets) {
  try {
    return load_scenario(st.base, sets);
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + entry + ": " + e.what());
  }
}

}  // namespace

std::size_t check_fidelity_study(const std::string& path, const std::vector<std::string>& overrides) {
  const FidelityStudy st = load_fidelity_study(path);
  for (const std::string& set : overrides) {
    if (override_key(set) == "controller") throw ConfigError(path + ": --set controller: the study runs its controllers list");
  }
  std::set<std::string> labels;  // run directories
  for (const std::string& c : st.controllers) {
    for (const NamedOverrides& f : st.friction_models) {
      const std::string entry = "friction_models[" + f.name + "] with " + c;
      if (!labels.insert(c + "_" + f.name).second) throw ConfigError(path + ": " + entry + ": its run directory " + c + "_" + f.name + " is another run's");
      const std::vector<std::string> sets = run_overrides(st, c, f, overrides);
      const Scenario run = load_entry(path, st, entry, sets);
      if (run.plant_name != "stepper") throw ConfigError(path + ": base: a fidelity study runs the stepper");
      if (run.controller().reference.kind != ReferenceSettings::Kind::kCubicSteps) {
        throw ConfigError(path + ": base: a fidelity study needs the cubic_steps reference and its exposure windows");
      }
      for (const NamedOverrides& w : st.windows) {
        const Scenario placed = load_entry(path, st, "windows[" + w.name + "]", with_window(sets, w));
        const double end_s = exposure_windows(placed.controller().reference).back().end_s;
        if (end_s > placed.duration_s + 1e-9) {
          throw ConfigError(path + ": windows[" + w.name + "]: the last window ends at " + num(end_s) + " s, after duration_s " +
                            num(placed.duration_s) + " s");
        }
      }
    }
  }
  return st.controllers.size() * st.friction_models.size();
}

nlohmann::json run_fidelity_study(const std::string& path, const std::vector<std::string>& overrides,
                                  const std::string& out_dir) {
  const std::size_t total = check_fidelity_study(path, overrides);  // every run and window validated first
  const FidelityStudy st = load_fidelity_study(path);
  fs::create_directories(out_dir + "/runs");
  const std::string out = fs::canonical(out_dir).string();
  std::ofstream csv(out + "/fidelity.csv");
  csv << "controller,friction_model,window,window_after_rise_s,exposure_rms_m,thesis_rms_m,max_abs_y1_m,friction_reversals\n";
  nlohmann::json cases = nlohmann::json::array();
  std::size_t done = 0;
  for (const std::string& c : st.controllers) {
    for (const NamedOverrides& f : st.friction_models) {
      const std::string label = c + "_" + f.name;
      std::fprintf(stderr, "\rhilnet study %s: run %zu/%zu %-60s", st.name.c_str(), ++done, total, label.c_str());
      const std::vector<std::string> sets = run_overrides(st, c, f, overrides);
      const std::string dir = out + "/runs/" + label;
      run_scenario({.scenario_path = st.base, .overrides = sets, .out_dir = dir, .quiet = true});
      // The windows are where the error is measured, not what the loop does:
      // every placement is evaluated on the same samples.
      const SamplesTable t = read_samples_csv(dir + "/samples.csv");
      for (std::size_t w = 0; w < st.windows.size(); ++w) {
        const Scenario placed = load_scenario(st.base, with_window(sets, st.windows[w]));
        const nlohmann::json m = stepper_metrics(t, placed);
        const ReferenceSettings& r = placed.controller().reference;
        const double after_rise_s = exposure_windows(r).at(0).start_s - (r.start_s + r.rise_time_s);
        const nlohmann::json thesis = st.thesis_rms_m.count(c) ? nlohmann::json(st.thesis_rms_m.at(c)) : nlohmann::json(nullptr);
        const nlohmann::json& rms = m["exposure_rms_m"];
        nlohmann::json row = {{"controller", c},
                              {"friction_model", f.name},
                              {"window", st.windows[w].name},
                              {"window_after_rise_s", after_rise_s},
                              {"exposure_rms_m", rms},
                              {"exposure_rms_per_window_m", m["exposure_rms_per_window_m"]},
                              {"thesis_rms_m", thesis},
                              {"spec_met", m["spec_met"]},
                              {"max_abs_y1_m", m["max_abs_y1_m"]},
                              {"friction_reversals", m["friction_reversals"]},
                              {"run", "runs/" + label}};
        row["ratio_to_thesis"] = thesis.is_null() || rms.is_null() ? nlohmann::json(nullptr)
                                                                   : nlohmann::json(rms.get<double>() / thesis.get<double>());
        cases.push_back(row);
        csv << c << "," << f.name << "," << st.windows[w].name << "," << num(after_rise_s) << ","
            << (rms.is_null() ? std::string() : num(rms.get<double>())) << ","
            << (thesis.is_null() ? std::string() : num(thesis.get<double>())) << "," << num(m["max_abs_y1_m"].get<double>())
            << "," << m["friction_reversals"].get<int>() << "\n";
      }
    }
  }
  std::fprintf(stderr, "\n");
  csv.close();
  // The assumptions (friction model and window) under which every thesis
  // figure comes out within kReproducedWithin.
  nlohmann::json reproducing = nlohmann::json::array();
  nlohmann::json closest = nullptr;
  double closest_worst = INFINITY;
  for (const NamedOverrides& f : st.friction_models) {
    for (const NamedOverrides& w : st.windows) {
      double worst = 0.0;  // the largest relative miss of a thesis figure
      nlohmann::json per_controller = nlohmann::json::object();
      for (const nlohmann::json& row : cases) {
        if (row["friction_model"] != f.name || row["window"] != w.name || row["ratio_to_thesis"].is_null()) continue;
        const double miss = std::fabs(row["ratio_to_thesis"].get<double>() - 1.0);
        worst = std::max(worst, miss);
        per_controller[row["controller"].get<std::string>()] = row["exposure_rms_m"];
      }
      // Only where every thesis figure was measured (a run whose windows all
      // held samples).
      if (per_controller.empty() || per_controller.size() != st.thesis_rms_m.size()) continue;
      const nlohmann::json combination = {{"friction_model", f.name}, {"window", w.name}, {"largest_miss", worst},
                                          {"exposure_rms_m", per_controller}};
      if (worst <= kReproducedWithin) reproducing.push_back(combination);
      if (worst < closest_worst) {
        closest_worst = worst;
        closest = combination;
      }
    }
  }
  const bool plotted = fidelity_plot(st, out);
  const nlohmann::json j = {{"study", "fidelity"},
                            {"scenario", st.name},
                            {"runs", total},
                            {"metrics",
                             {{"cases", cases},
                              {"reproduced_within", kReproducedWithin},
                              {"combinations", st.friction_models.size() * st.windows.size()},
                              {"reproducing_every_thesis_figure", reproducing},
                              {"closest", closest}}},
                            {"plots", plotted ? nlohmann::json::array({"fidelity.png"}) : nlohmann::json::array()}};
  std::ofstream(out + "/summary.json") << j.dump(2) << "\n";
  return j;
}

std::string human_fidelity_summary(const nlohmann::json& j, const std::string& out_dir) {
  std::ostringstream os;
  const nlohmann::json& m = j["metrics"];
  os << j["scenario"].get<std::string>() << " (fidelity, " << j["runs"].get<int>() << " runs)\n";
  // A line per run: the first placement's figure, the range over the others,
  // and the last placement's.
  const nlohmann::json& cases = m["cases"];
  for (std::size_t i = 0; i < cases.size();) {
    std::size_t end = i;
    double lo = INFINITY, hi = 0.0;
    while (end < cases.size() && cases[end]["controller"] == cases[i]["controller"] &&
           cases[end]["friction_model"] == cases[i]["friction_model"]) {
      if (end > i && cases[end]["exposure_rms_m"].is_number()) {
        lo = std::min(lo, cases[end]["exposure_rms_m"].get<double>());
        hi = std::max(hi, cases[end]["exposure_rms_m"].get<double>());
      }
      ++end;
    }
    auto nm = [](const nlohmann::json& v) { return v.is_number() ? num(v.get<double>() * 1e9) + " nm" : std::string("n/a"); };
    os << "  " << cases[i]["controller"].get<std::string>() << ", friction " << cases[i]["friction_model"].get<std::string>()
       << ": " << cases[i]["window"].get<std::string>() << " " << nm(cases[i]["exposure_rms_m"]);
    if (end - i > 1) {
      os << ", the other " << end - i - 1 << " windows "
         << (std::isfinite(lo) ? num(lo * 1e9) + "-" + num(hi * 1e9) + " nm" : std::string("n/a")) << " ("
         << cases[end - 1]["window"].get<std::string>() << " " << nm(cases[end - 1]["exposure_rms_m"]) << ")";
    }
    if (!cases[i]["thesis_rms_m"].is_null()) os << "; thesis " << nm(cases[i]["thesis_rms_m"]);
    os << "\n";
    i = end;
  }
  const double within = m["reproduced_within"].get<double>() * 100;
  if (m["closest"].is_null()) {
    os << "  no thesis figure to compare with (thesis_rms_m)\n";
  } else if (m["reproducing_every_thesis_figure"].empty()) {
    os << "  no combination reproduces every thesis figure within " << num(within) << " %";
    if (!m["closest"].is_null()) {
      os << "; closest: friction " << m["closest"]["friction_model"].get<std::string>() << ", window "
         << m["closest"]["window"].get<std::string>() << " (largest miss " << num(m["closest"]["largest_miss"].get<double>() * 100)
         << " %)";
    }
    os << "\n";
  } else {
    for (const nlohmann::json& c : m["reproducing_every_thesis_figure"]) {
      os << "  every thesis figure within " << num(within) << " %: friction " << c["friction_model"].get<std::string>()
         << ", window " << c["window"].get<std::string>() << "\n";
    }
    os << "  (" << m["reproducing_every_thesis_figure"].size() << " of " << m["combinations"].get<int>()
       << " combinations of friction model and window: isolated points say the figures are consistent with an"
          " assumption, not that it is the thesis's; see the table)\n";
  }
  os << "  outputs " << out_dir << "/{summary.json,fidelity.csv,fidelity.png,runs/}\n";
  return os.str();
}

}  // namespace hilnet
