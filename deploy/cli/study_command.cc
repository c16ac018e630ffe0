#include "deploy/cli/study_command.h"

#include "analysis/samples_table.h"
#include "common/config_node.h"
#include "common/yaml_json.h"
#include "deploy/cli/failover_study.h"
#include "deploy/cli/fidelity_study.h"
#include "deploy/cli/plots.h"
#include "deploy/cli/run_command.h"
#include "deploy/cli/study_header.h"
#include "deploy/cli/swap_study.h"
#include "run/scenario.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

namespace hilnet {

namespace fs = std::filesystem;

namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(9);
  os << v;
  return os.str();
}

// The settled A/D amplitude of a sine run: half its peak-to-peak after settle_s.
double sine_amplitude_m(const std::string& run_dir, double settle_s) {
  const SamplesTable t = read_samples_csv(run_dir + "/samples.csv");
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (t.column("t_s")[i] < settle_s) continue;
    lo = std::min(lo, t.column("position_m")[i]);
    hi = std::max(hi, t.column("position_m")[i]);
  }
  return (hi - lo) / 2;
}

// Tracking error and how much of the time s stays inside the boundary layer,
// after settle_s (controller_signal_0 is s, controller_signal_1 is Phi).
nlohmann::json sliding_run_metrics(const std::string& dir, double settle_s) {
  const SamplesTable t = read_samples_csv(dir + "/samples.csv");
  double max_e = 0, sum_e2 = 0, inside = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (t.column("t_s")[i] < settle_s || std::isnan(t.column("reference_position_m")[i])) continue;
    const double e = t.column("position_m")[i] - t.column("reference_position_m")[i];
    max_e = std::max(max_e, std::fabs(e));
    sum_e2 += e * e;
    inside += std::fabs(t.column("controller_signal_0")[i]) <= t.column("controller_signal_1")[i] ? 1 : 0;
    ++n;
  }
  return {{"tracking_error_max_m", max_e},
          {"tracking_error_rms_m", n ? std::sqrt(sum_e2 / static_cast<double>(n)) : 0.0},
          {"inside_boundary_layer_fraction", n ? inside / static_cast<double>(n) : 0.0}};
}

// Thesis Figs. 5-6 to 5-11: trajectory, tracking error, and s inside +-Phi, over four periods.
void sliding_plot(const std::string& dir, const std::string& title, double from_s, double frequency_hz) {
  std::ofstream gp(dir + "/sliding.gp");
  const double to_s = from_s + 4.0 / frequency_hz;
  gp << "set datafile separator ','\nset terminal pngcairo size 900,900 font 'Sans,10'\nset grid\n"
     << "set output 'sliding.png'\nset multiplot layout 3,1 title " << gnuplot_text(title) << " noenhanced\n"
     << "set xrange [" << from_s << ":" << to_s << "]\nset ylabel 'position [um]'\n"
     << "plot 'samples.csv' every ::1 using 1:($2*1e6) with lines title 'reference', '' every ::1 using 1:($3*1e6) with lines title 'position (A/D)'\n"
     << "set ylabel 'error [um]'\nplot '' every ::1 using 1:(($3-$2)*1e6) with lines title 'tracking error'\n"
     << "set ylabel 's [m/s]'\nset xlabel 'time [s]'\n"
     << "plot '' every ::1 using 1:(column('controller_signal_0')) with lines title 's', '' every ::1 using 1:(column('controller_signal_1')) with lines dt 2 title '+Phi', '' every ::1 using 1:(-column('controller_signal_1')) with lines dt 2 title '-Phi'\n"
     << "unset multiplot\n";
  gp.close();
  run_gnuplot(dir + "/sliding.gp", dir + "/sliding_plot.log");
}

std::string controller_kind(const std::string& type) {
  if (type == "lead_lag") return "leadlag";
  return type;  // feedback_linearization, sliding
}

struct Study {
  std::string file, name, kind, base;
  std::vector<std::string> controllers;
  std::vector<double> values;  // start_m or added_mass_g
  std::vector<std::string> common;  // overrides for every run
  double step_m = 25e-6, amplitude_m = 50e-6, frequency_hz = 40.0, settle_s = 0.5;
  // sine_mass: plant mechanisms that could change the added mass's effect,
  // each run with mechanism_controller at every added mass.
  std::string mechanism_controller;
  std::vector<NamedOverrides> mechanisms;
  std::vector<double> mechanism_masses_g;
};

Study load_study(const std::string& path) {
  const nlohmann::json tree = load_yaml_file(path);
  ConfigNode n(&tree, path, "");
  Study s;
  s.file = path;
  s.kind = n.required_text("study", {"operating_points", "sine_mass", "sliding", "latency"});
  s.name = n.required_text("scenario");
  n.text("description", "");
  s.base = (fs::path(path).parent_path() / n.required_text("base")).string();
  if (!fs::is_regular_file(s.base)) n.fail("base", "no scenario file " + s.base);
  if (!tree.contains("controllers") || !tree["controllers"].is_array() || tree["controllers"].empty()) {
    n.fail("controllers", "expected a non-empty list of controller names");
  }
  n.skip("controllers");
  for (const auto& c : tree["controllers"]) {
    if (!c.is_string()) n.fail("controllers", "expected controller names");
    n.check_name("controllers", c.get<std::string>());  // each run's directory is named after it
    s.controllers.push_back(c.get<std::string>());
  }
  const std::string values_key = s.kind == "operating_points" ? "start_m"
                                 : s.kind == "sine_mass"      ? "added_mass_g"
                                 : s.kind == "latency"        ? "latency_s"
                                                              : "lambda_rad_s";
  s.values = n.numbers(values_key, {});
  if (s.values.empty()) n.fail(values_key, "expected a non-empty list of numbers");
  s.step_m = n.number("step_m", s.step_m, 1e-9, 1e-3);
  s.amplitude_m = n.number("amplitude_m", s.amplitude_m, 1e-9, 1e-3);
  s.frequency_hz = n.number("frequency_hz", s.frequency_hz, 1e-3, 1e3);
  s.settle_s = n.number("settle_s", s.settle_s, 0, 100);
  if (s.kind == "sine_mass" && n.has("mechanisms")) {
    ConfigNode m = n.child("mechanisms");
    s.mechanism_controller = m.required_text("controller");
    m.check_name("controller", s.mechanism_controller);
    s.mechanisms = read_named_overrides(m, "variants");
    for (const NamedOverrides& v : s.mechanisms) require_override_keys(m, "variants", v, "bearing.", {"bearing.added_mass_kg"});
    s.mechanism_masses_g = m.numbers("added_mass_g", s.values);
    if (s.mechanism_masses_g.empty()) m.fail("added_mass_g", "expected a non-empty list of numbers");
    m.finish();
  }
  if (const nlohmann::json* set = n.raw("set"); set != nullptr) s.common = overrides_of(n, "set", *set);
  n.finish();
  return s;
}

// One run of the study: its directory label and the overrides of the base scenario.
std::pair<std::string, std::vector<std::string>> study_run(const Study& st, const std::string& controller, double v,
                                                           const std::vector<std::string>& overrides) {
  std::vector<std::string> sets = st.common;
  sets.push_back("controller=" + controller);
  std::string label;
  if (st.kind == "latency") {
    sets.push_back("lockstep.latency_s=" + num(v));
    label = controller + "_d_" + num(v * 1e6) + "us";
  } else if (st.kind == "operating_points") {
    sets.push_back("bearing.initial_position_m=" + num(v));
    sets.push_back("reference.type=step");
    sets.push_back("reference.initial_m=" + num(v));
    sets.push_back("reference.final_m=" + num(v + st.step_m));
    label = controller + "_start_" + num(v * 1e6) + "um";
  } else {
    if (st.kind == "sine_mass") sets.push_back("bearing.added_mass_kg=" + num(v * 1e-3));
    else sets.push_back("controller_params.lambda_rad_s=" + num(v));
    sets.push_back("reference.type=sine");
    sets.push_back("reference.amplitude_m=" + num(st.amplitude_m));
    sets.push_back("reference.frequency_hz=" + num(st.frequency_hz));
    sets.push_back("reference.start_s=0.1");
    label = st.kind == "sine_mass" ? controller + "_plus_" + num(v) + "g" : controller + "_lambda_" + num(v);
  }
  sets.insert(sets.end(), overrides.begin(), overrides.end());
  return {label, sets};
}

// One run of a sine_mass mechanism: the controller's run at added mass v with
// the mechanism's overrides.
std::pair<std::string, std::vector<std::string>> mechanism_run(const Study& st, const NamedOverrides& mechanism, double v,
                                                               const std::vector<std::string>& overrides) {
  auto [label, sets] = study_run(st, st.mechanism_controller, v, mechanism.sets);
  sets.insert(sets.end(), overrides.begin(), overrides.end());
  return {st.mechanism_controller + "_" + mechanism.name + "_plus_" + num(v) + "g", sets};
}

}  // namespace

bool is_study_file(const std::string& path) {
  const nlohmann::json tree = load_yaml_file(path);
  return tree.is_object() && tree.contains("study");
}

namespace {
std::string study_kind(const std::string& path) { return load_yaml_file(path).value("study", ""); }
}  // namespace

std::size_t check_study(const std::string& path, const std::vector<std::string>& overrides) {
  if (study_kind(path) == "swap") return check_swap_study(path, overrides);
  if (study_kind(path) == "failover") return check_failover_study(path, overrides);
  if (study_kind(path) == "fidelity") return check_fidelity_study(path, overrides);
  const Study st = load_study(path);
  std::set<std::string> labels;  // run directories: two runs in one would mix their files
  auto check = [&](const std::pair<std::string, std::vector<std::string>>& run) {
    if (!labels.insert(run.first).second) throw ConfigError(path + ": two runs of the study would share runs/" + run.first);
    load_scenario(st.base, run.second);
  };
  for (const auto& controller : st.controllers) {
    for (double v : st.values) check(study_run(st, controller, v, overrides));
  }
  for (const auto& mechanism : st.mechanisms) {
    for (double v : st.mechanism_masses_g) check(mechanism_run(st, mechanism, v, overrides));
  }
  return st.controllers.size() * st.values.size() + st.mechanisms.size() * st.mechanism_masses_g.size();
}

nlohmann::json run_study(const std::string& path, const std::vector<std::string>& overrides, const std::string& out_dir) {
  if (study_kind(path) == "swap") return run_swap_study(path, overrides, out_dir);
  if (study_kind(path) == "failover") return run_failover_study(path, overrides, out_dir);
  if (study_kind(path) == "fidelity") return run_fidelity_study(path, overrides, out_dir);
  check_study(path, overrides);  // every run is validated before the first one starts
  const Study st = load_study(path);
  fs::create_directories(out_dir + "/runs");
  nlohmann::json runs = nlohmann::json::array();
  std::ofstream csv(out_dir + "/study.csv");
  csv << (st.kind == "operating_points" ? "controller,start_m,stable,contact,overshoot_pct,settling_time_s\n"
          : st.kind == "sine_mass"      ? "controller,added_mass_g,amplitude_m\n"
          : st.kind == "latency"        ? "controller,latency_s,exposure_rms_m,max_abs_y1_m,spec_met\n"
                                        : "controller,lambda_rad_s,tracking_error_max_m,tracking_error_rms_m,inside_boundary_layer_fraction\n");
  nlohmann::json metrics;
  std::size_t done = 0;
  const std::size_t total = st.controllers.size() * st.values.size() + st.mechanisms.size() * st.mechanism_masses_g.size();
  std::string mode;
  for (const auto& controller : st.controllers) {
    nlohmann::json per_controller = {{"amplitude_m", nlohmann::json::object()}, {"contact_at_g", nlohmann::json::array()}};
    for (double v : st.values) {
      const auto [label, sets] = study_run(st, controller, v, overrides);
      const std::string dir = out_dir + "/runs/" + label;
      std::fprintf(stderr, "\rhilnet study %s: run %zu/%zu %-60s", st.name.c_str(), ++done, total, label.c_str());
      const nlohmann::json s = run_scenario({.scenario_path = st.base, .overrides = sets, .out_dir = dir, .quiet = true});
      mode = s["mode"].get<std::string>();
      if (st.kind == "operating_points") {
        const bool contact = s["contact"].get<bool>();
        const bool stable = !contact && !s["metrics"]["settling_time_s"].is_null();
        runs.push_back({{"controller", controller}, {"start_m", v}, {"stable", stable}, {"contact", contact},
                        {"overshoot_pct", s["metrics"]["overshoot_pct"]}, {"run", "runs/" + label}});
        csv << controller << "," << num(v) << "," << stable << "," << contact << ","
            << (s["metrics"]["overshoot_pct"].is_null() ? "" : num(s["metrics"]["overshoot_pct"].get<double>())) << ","
            << (s["metrics"]["settling_time_s"].is_null() ? "" : num(s["metrics"]["settling_time_s"].get<double>()))
            << "\n";
      } else if (st.kind == "latency") {
        const nlohmann::json& m = s["metrics"];
        per_controller["latency_s"].push_back(v);
        per_controller["exposure_rms_m"].push_back(m["exposure_rms_m"]);
        per_controller["max_abs_y1_m"].push_back(m["max_abs_y1_m"]);
        per_controller["spec_met"].push_back(m["spec_met"]);
        csv << controller << "," << num(v) << ","
            << (m["exposure_rms_m"].is_null() ? "" : num(m["exposure_rms_m"].get<double>())) << ","
            << num(m["max_abs_y1_m"].get<double>()) << "," << m["spec_met"].get<bool>() << "\n";
      } else if (st.kind == "sine_mass") {
        // A run whose target stuck to a pole face has no amplitude to compare.
        const bool contact = s["contact"].get<bool>();
        const double a = sine_amplitude_m(dir, st.settle_s);
        per_controller["amplitude_m"][num(v)] = contact ? nlohmann::json(nullptr) : nlohmann::json(a);
        if (contact) per_controller["contact_at_g"].push_back(v);
        csv << controller << "," << num(v) << "," << (contact ? "" : num(a)) << "\n";
      } else {
        const nlohmann::json r = sliding_run_metrics(dir, st.settle_s);
        metrics["runs"][controller][num(v)] = r;
        csv << controller << "," << num(v) << "," << num(r["tracking_error_max_m"].get<double>()) << ","
            << num(r["tracking_error_rms_m"].get<double>()) << "," << num(r["inside_boundary_layer_fraction"].get<double>())
            << "\n";
        sliding_plot(dir, controller + ", lambda = " + num(v) + " rad/s", st.settle_s, st.frequency_hz);
      }
    }
    if (st.kind == "latency") {
      // The smallest added delay at which the 10 nm spec no longer holds.
      nlohmann::json loss = nullptr;
      for (std::size_t i = 0; i < st.values.size(); ++i) {
        if (!per_controller["spec_met"][i].get<bool>()) {
          loss = st.values[i];
          break;
        }
      }
      per_controller.erase("amplitude_m");
      per_controller.erase("contact_at_g");
      per_controller["spec_loss_delay_s"] = loss;
      metrics["controllers"][controller] = per_controller;
    }
    if (st.kind == "sine_mass") {
      std::ifstream in(out_dir + "/runs/" + controller + "_plus_" + num(st.values[0]) + "g/run_config.json");
      const auto cfg = nlohmann::json::parse(in);
      per_controller["kind"] = controller_kind(cfg["controller_params"]["type"].get<std::string>());
      const nlohmann::json a0 = per_controller["amplitude_m"][num(st.values[0])];
      for (double v : st.values) {
        const nlohmann::json a = per_controller["amplitude_m"][num(v)];
        const bool both = !a0.is_null() && !a.is_null();
        per_controller["change_m"][num(v)] = both ? nlohmann::json(a.get<double>() - a0.get<double>()) : nlohmann::json(nullptr);
        per_controller["change_pct"][num(v)] =
            both ? nlohmann::json(100.0 * (a.get<double>() - a0.get<double>()) / a0.get<double>()) : nlohmann::json(nullptr);
      }
      metrics["controllers"][controller] = per_controller;
    }
  }
  // The mechanisms: the amplitude at every added mass and its change from the
  // mechanism's own run without added mass.
  if (!st.mechanisms.empty()) {
    // A row per mechanism: its amplitude and change at each added mass.
    std::ofstream mcsv(out_dir + "/mechanisms.csv");
    mcsv << "controller,mechanism";
    for (double v : st.mechanism_masses_g) mcsv << ",amplitude_" << num(v) << "g_m,change_" << num(v) << "g_pct";
    mcsv << "\n";
    metrics["mechanisms"] = nlohmann::json::array();
    for (const auto& mechanism : st.mechanisms) {
      nlohmann::json row = {{"name", mechanism.name}, {"controller", st.mechanism_controller}, {"set", mechanism.sets}};
      nlohmann::json a0 = nullptr;
      mcsv << st.mechanism_controller << "," << mechanism.name;
      for (double v : st.mechanism_masses_g) {
        const auto [label, sets] = mechanism_run(st, mechanism, v, overrides);
        const std::string dir = out_dir + "/runs/" + label;
        std::fprintf(stderr, "\rhilnet study %s: run %zu/%zu %-60s", st.name.c_str(), ++done, total, label.c_str());
        const nlohmann::json s = run_scenario({.scenario_path = st.base, .overrides = sets, .out_dir = dir, .quiet = true});
        const nlohmann::json a = s["contact"].get<bool>() ? nlohmann::json(nullptr) : nlohmann::json(sine_amplitude_m(dir, st.settle_s));
        if (v == st.mechanism_masses_g[0]) a0 = a;
        const bool both = !a0.is_null() && !a.is_null();
        const nlohmann::json change = both ? nlohmann::json(100.0 * (a.get<double>() - a0.get<double>()) / a0.get<double>()) : nlohmann::json(nullptr);
        row["amplitude_m"][num(v)] = a;
        row["change_pct"][num(v)] = change;
        mcsv << "," << (a.is_null() ? "" : num(a.get<double>())) << "," << (change.is_null() ? "" : num(change.get<double>()));
      }
      mcsv << "\n";
      metrics["mechanisms"].push_back(row);
    }
  }
  std::fprintf(stderr, "\n");
  csv.close();
  if (st.kind == "operating_points") {
    metrics["points"] = runs;
    // The smallest distance from the centre at which each controller went unstable.
    auto unstable_from = [&](const std::string& kind_prefix) -> nlohmann::json {
      double best = INFINITY;
      for (const auto& p : runs) {
        if (p["controller"].get<std::string>().rfind(kind_prefix, 0) == 0 && !p["stable"].get<bool>()) {
          best = std::min(best, std::fabs(p["start_m"].get<double>()));
        }
      }
      return std::isfinite(best) ? nlohmann::json(best) : nlohmann::json(nullptr);
    };
    metrics["linear_unstable_from_m"] = unstable_from("leadlag");
    metrics["fl_unstable_from_m"] = unstable_from("feedback_linearization");
  }
  // Plot from study.csv.
  std::ofstream gp(out_dir + "/study.gp");
  gp << "set datafile separator ','\nset terminal pngcairo size 900,540 font 'Sans,10'\nset grid\nset key top left\n";
  if (st.kind == "operating_points") {
    gp << "set output 'operating_points.png'\nset title 'Overshoot of 25 um steps by start position (unstable runs left out)'\n"
       << "set xlabel 'start position [um]'\nset ylabel 'overshoot [%]'\nplot ";
    for (std::size_t i = 0; i < st.controllers.size(); ++i) {
      const std::string c = gnuplot_text(st.controllers[i]);
      gp << (i ? ", " : "") << "'study.csv' every ::1 using ((strcol(1) eq " << c
         << " && strcol(3) eq '1') ? $2*1e6 : 1/0):5 with linespoints title " << c << " noenhanced";
    }
  } else if (st.kind == "sine_mass") {
    gp << "set output 'sine_mass.png'\nset title 'Sine amplitude with added mass'\n"
       << "set xlabel 'added mass [g]'\nset ylabel 'amplitude [um]'\nplot ";
    for (std::size_t i = 0; i < st.controllers.size(); ++i) {
      const std::string c = gnuplot_text(st.controllers[i]);
      gp << (i ? ", " : "") << "'study.csv' every ::1 using (strcol(1) eq " << c
         << " ? $2 : 1/0):($3*1e6) with linespoints title " << c << " noenhanced";
    }
  } else if (st.kind == "latency") {
    gp << "set output 'latency.png'\nset title 'Worst exposure-window RMS of the y2 error against added loop latency'\n"
       << "set xlabel 'added latency d [ms]'\nset ylabel 'exposure RMS [nm]'\nset logscale y\nset key top left\n"
       << "plot 10 with lines dt 2 lc rgb 'red' title '10 nm spec'";
    for (const auto& name : st.controllers) {
      const std::string c = gnuplot_text(name);
      gp << ", 'study.csv' every ::1 using (strcol(1) eq " << c << " ? $2*1e3 : 1/0):($3*1e9) "
         << "with linespoints title " << c << " noenhanced";
    }
  } else {
    gp << "set output 'sliding.png'\nset title 'Tracking error of the 40 Hz sine by lambda'\n"
       << "set xlabel 'lambda [rad/s]'\nset ylabel 'error [um]'\nplot 'study.csv' every ::1 using 2:($3*1e6) with linespoints title 'max |error|', '' every ::1 using 2:($4*1e6) "
          "with linespoints title 'rms error'";
  }
  gp << "\n";
  gp.close();
  const bool plotted = run_gnuplot(out_dir + "/study.gp", out_dir + "/plots.log");
  nlohmann::json plots = plotted ? nlohmann::json::array({st.kind + ".png"}) : nlohmann::json::array();
  if (!st.mechanisms.empty()) {
    // The change at each added mass, a bar per mechanism; the controller's own
    // figure without any as a dashed line.
    const std::string masses = num(st.mechanism_masses_g.back());
    const std::size_t last_change_column = 2 + 2 * st.mechanism_masses_g.size();
    std::ofstream mgp(out_dir + "/mechanisms.gp");
    mgp << "set datafile separator ','\nset terminal pngcairo size 900,560 font 'Sans,10'\nset grid y\n"
        << "set output 'mechanisms.png'\nset title "
        << gnuplot_text("Amplitude change of " + st.mechanism_controller + " with +" + masses + " g, by plant mechanism")
        << " noenhanced\nset ylabel 'change [%]'\nset style fill solid 0.6\n"
        << "set boxwidth 0.6\nset xtics rotate by -35 noenhanced\nset yrange [*<0:0<*]\nset xzeroaxis\nset key top left\nset rmargin 8\nset bmargin 12\n"
        << "plot 'mechanisms.csv' every ::1 using 0:" << last_change_column
        << ":xtic(2) with boxes title 'with the mechanism'";
    // (only when the study runs that controller on its own too)
    const nlohmann::json own = metrics["controllers"].contains(st.mechanism_controller)
                                   ? metrics["controllers"][st.mechanism_controller]["change_pct"].value(masses, nlohmann::json())
                                   : nlohmann::json();
    if (own.is_number()) mgp << ", " << own.get<double>() << " with lines dt 2 lc rgb 'black' title 'as modelled'";
    mgp << "\n";
    mgp.close();
    if (run_gnuplot(out_dir + "/mechanisms.gp", out_dir + "/mechanisms_plot.log")) plots.push_back("mechanisms.png");
  }
  nlohmann::json summary = {{"scenario", st.name}, {"study", st.kind}, {"mode", mode}, {"runs", total},
                            {"metrics", metrics}, {"plots", plots}};
  std::ofstream(out_dir + "/summary.json") << summary.dump(2) << "\n";
  return summary;
}

std::string human_study_summary(const nlohmann::json& j, const std::string& out_dir) {
  std::ostringstream os;
  if (j["study"] == "fidelity") return human_fidelity_summary(j, out_dir);
  if (j["study"] == "swap") {
    os << j["scenario"].get<std::string>() << " (swap at " << num(j["swap_at_s"].get<double>()) << " s)\n";
    for (const auto& [label, m] : j["metrics"].items()) {
      os << "  " << label << ": swap transient " << num(m["swap_transient_m"].get<double>() * 1e6) << " um over "
         << num(j["window_s"].get<double>() * 1e3) << " ms, takeover after "
         << (m["takeover_samples"].is_null() ? std::string("(none)") : num(m["takeover_samples"].get<double>()))
         << " samples, " << m["takeovers"].get<int>() << " hand-over(s)\n";
    }
    os << "  outputs " << out_dir << "/{summary.json,swap_transient.png,runs/}\n";
    return os.str();
  }
  if (j["study"] == "tuning") {
    const auto& m = j["metrics"]["tuned"];
    auto um = [&](const char* key) { return num(m[key].get<double>() * 1e6) + " um"; };
    os << j["scenario"].get<std::string>() << " (" << j["set"].get<std::string>() << " at "
       << num(j["tuned_at_s"].get<double>()) << " s)\n"
       << "  in effect at sample " << (m["switched_at_seq"].is_null() ? std::string("(never)") : num(m["switched_at_seq"].get<double>()))
       << " for sample " << m["requested_at_seq"].get<uint64_t>() << "\n"
       << "  over " << num(j["window_s"].get<double>() * 1e3) << " ms: beyond both runs " << um("excursion_beyond_both_m")
       << ", from the new parameters' run " << um("deviation_from_new_parameters_throughout_m") << ", gap between the runs "
       << um("trajectory_gap_m") << "\n"
       << "  outputs " << out_dir << "/{summary.json,runs/}\n";
    return os.str();
  }
  if (j["study"] == "failover") {
    const auto& m = j["metrics"];
    auto show = [](const nlohmann::json& v) { return v.is_null() ? std::string("n/a") : num(v.get<double>()); };
    os << j["scenario"].get<std::string>() << " (" << j["kills"].get<int>() << " kills)\n"
       << "  takeover p50 " << show(m["takeover_samples_p50"]) << " samples, max " << show(m["takeover_samples_max"])
       << ", kills without takeover " << m["kills_without_takeover"].get<int>() << "\n"
       << "  contacts " << m["contacts"].get<int>() << ", watchdog trips " << m["watchdog_trips"].get<int>()
       << ", runs lost to a Fast DDS shared-memory mutex " << m["runs_lost_to_shm_mutex"].get<int>()
       << ", to host stalls before the kill " << m["runs_lost_to_host_stalls_before_the_kill"].get<int>() << "\n"
       << "  outputs " << out_dir << "/{summary.json,failover.csv,failover.png,runs/}\n";
    return os.str();
  }
  os << j["scenario"].get<std::string>() << " (" << j["study"].get<std::string>() << ", " << j["runs"].get<int>()
     << " runs, " << j["mode"].get<std::string>() << ")\n";
  const auto& m = j["metrics"];
  if (m.contains("points")) {
    auto show = [](const nlohmann::json& v) { return v.is_null() ? std::string("stable to the faces") : num(v.get<double>() * 1e6) + " um"; };
    os << "  lead-lag unstable from             " << show(m["linear_unstable_from_m"]) << "\n"
       << "  feedback linearisation unstable from " << show(m["fl_unstable_from_m"]) << "\n";
  } else if (m.contains("runs")) {
    for (const auto& [name, runs] : m["runs"].items()) {
      for (const auto& [lambda, r] : runs.items()) {
        os << "  " << name << ", lambda " << lambda << " rad/s: max |error| "
           << num(r["tracking_error_max_m"].get<double>() * 1e6) << " um, rms "
           << num(r["tracking_error_rms_m"].get<double>() * 1e6) << " um, s inside the boundary layer "
           << num(100 * r["inside_boundary_layer_fraction"].get<double>()) << " % of the time\n";
      }
    }
  } else if (j["study"] == "latency") {
    for (const auto& [name, c] : m["controllers"].items()) {
      os << "  " << name << ": exposure RMS";
      for (std::size_t i = 0; i < c["latency_s"].size(); ++i) {
        const auto& r = c["exposure_rms_m"][i];
        os << "  d=" << num(c["latency_s"][i].get<double>() * 1e3) << " ms " << (r.is_null() ? std::string("n/a") : num(r.get<double>() * 1e9) + " nm");
      }
      os << "\n    spec lost from d = "
         << (c["spec_loss_delay_s"].is_null() ? std::string("(never in the sweep)") : num(c["spec_loss_delay_s"].get<double>() * 1e3) + " ms")
         << "\n";
    }
  } else {
    for (const auto& [name, c] : m["controllers"].items()) {
      os << "  " << name << ":";
      for (const auto& [g, a] : c["amplitude_m"].items()) {
        os << "  +" << g << " g " << (a.is_null() ? std::string("contact") : num(a.get<double>() * 1e6) + " um");
      }
      os << "\n";
    }
    for (const auto& row : m.value("mechanisms", nlohmann::json::array())) {
      os << "  " << row["controller"].get<std::string>() << " with " << row["name"].get<std::string>() << ":";
      for (const auto& [g, c] : row["change_pct"].items()) {
        if (g != "0") os << "  +" << g << " g " << (c.is_null() ? std::string("contact") : num(c.get<double>()) + " %");
      }
      os << "\n";
    }
  }
  os << "  outputs " << out_dir << "/{summary.json,study.csv,*.png,runs/}\n";
  return os.str();
}

}  // namespace hilnet
