#include "deploy/cli/bode_command.h"

#include "analysis/bearing_loop_model.h"
#include "analysis/samples_table.h"
#include "common/yaml_json.h"
#include "controller_client/frequency.h"
#include "deploy/cli/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <complex>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

namespace hilnet {

namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

double deg(double rad) { return rad * 180.0 / kPi; }
double db(Complex v) { return 20.0 * std::log10(std::abs(v)); }

// The single-bin DFT of column x over samples [first, end) at f.
Complex dft(std::span<const double> x, uint64_t first, uint64_t end, double f_hz, double T) {
  Complex sum = 0.0;
  for (uint64_t k = first; k < end; ++k) sum += x[k] * std::exp(Complex(0.0, -2.0 * kPi * f_hz * static_cast<double>(k) * T));
  return sum;
}

// Phase in degrees on the branch nearest `near_deg`.
double phase_near(Complex v, double near_deg) {
  double p = deg(std::arg(v));
  while (p - near_deg > 180.0) p -= 360.0;
  while (p - near_deg < -180.0) p += 360.0;
  return p;
}

// Points {f_hz, mag_db, phase_deg}. With a model each phase is put on the
// branch nearest the model's at that frequency (one corrupted point cannot
// shift the rest by 360 degrees); without, on the previous point's branch,
// the first within 180 degrees of -180, as loop phases are usually drawn.
nlohmann::json to_points(const std::vector<double>& f, const std::vector<Complex>& v, const std::vector<Complex>* model) {
  nlohmann::json out = nlohmann::json::array();
  double previous = -180.0, model_previous = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    double near = previous;
    if (model != nullptr) {
      model_previous = i == 0 ? phase_near((*model)[0], -180.0) : phase_near((*model)[i], model_previous);
      near = model_previous;
    }
    const double p = phase_near(v[i], near);
    out.push_back({{"f_hz", f[i]}, {"mag_db", db(v[i])}, {"phase_deg", p}});
    previous = p;
  }
  return out;
}

nlohmann::json model_points(const std::vector<double>& f, const std::vector<Complex>& v) {
  return to_points(f, v, &v);
}

nlohmann::json opt(const std::optional<double>& v, double scale = 1.0) {
  return v ? nlohmann::json(*v * scale) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json measured_margins(const nlohmann::json& points) {
  nlohmann::json m = {{"crossover_hz", nullptr}, {"phase_margin_deg", nullptr}, {"gain_margin_db", nullptr},
                      {"phase_crossover_hz", nullptr}, {"delay_margin_s", nullptr}};
  auto lerp = [](double a, double b, double u) { return a + (b - a) * u; };
  for (std::size_t i = 1; i < points.size(); ++i) {
    const double m0 = points[i - 1]["mag_db"], m1 = points[i]["mag_db"];
    if (m["crossover_hz"].is_null() && m0 >= 0.0 && m1 < 0.0) {
      const double u = m0 / (m0 - m1);
      const double lf = lerp(std::log(points[i - 1]["f_hz"].get<double>()), std::log(points[i]["f_hz"].get<double>()), u);
      const double fc = std::exp(lf);
      const double phase = lerp(points[i - 1]["phase_deg"], points[i]["phase_deg"], u);
      double pm = std::fmod(phase + 180.0, 360.0);
      if (pm > 180.0) pm -= 360.0;
      if (pm <= -180.0) pm += 360.0;
      m["crossover_hz"] = fc;
      m["phase_margin_deg"] = pm;
      m["delay_margin_s"] = pm / (360.0 * fc);
    }
    // Phase crossover above the gain crossover: phase through -180 (mod 360).
    const double p0 = points[i - 1]["phase_deg"], p1 = points[i]["phase_deg"];
    const double k0 = std::floor((p0 + 180.0) / 360.0), k1 = std::floor((p1 + 180.0) / 360.0);
    if (!m["crossover_hz"].is_null() && m["gain_margin_db"].is_null() && k0 != k1) {
      const double target = std::max(k0, k1) * 360.0 - 180.0;
      const double u = (target - p0) / (p1 - p0);
      m["gain_margin_db"] = -lerp(m0, m1, u);
      m["phase_crossover_hz"] = std::exp(lerp(std::log(points[i - 1]["f_hz"].get<double>()), std::log(points[i]["f_hz"].get<double>()), u));
    }
  }
  return m;
}

namespace {

// 1, 2 and 5 of every decade in [lo, hi], labelled: a log axis labels only
// the decades by default.
std::string log_tics(double lo, double hi) {
  std::string tics;
  for (double decade = std::pow(10.0, std::floor(std::log10(lo))); decade <= hi; decade *= 10.0) {
    for (const double k : {1.0, 2.0, 5.0}) {
      const double v = k * decade;
      if (v < lo || v > hi) continue;
      char item[48];
      std::snprintf(item, sizeof item, "%s\"%g\" %g", tics.empty() ? "" : ", ", v, v);
      tics += item;
    }
  }
  return "(" + tics + ")";
}

// v to one decimal and its unit; "n/a" alone when there is none.
std::string figure(const nlohmann::json& v, const char* unit) {
  if (!v.is_number()) return "n/a";
  char text[48];
  std::snprintf(text, sizeof text, "%.1f%s", v.get<double>(), unit);
  return text;
}

// bode.png: -L and the plant, measured against the model; the measured
// crossover and phase crossover marked, the margins written beside them,
// the key outside the data.
std::string bode_script(const nlohmann::json& out, double f_lo, double f_hi) {
  std::ostringstream gp;
  const std::string data = "'bode.csv' every ::1 using 1:";
  const nlohmann::json none = nlohmann::json::object();
  const nlohmann::json& model = out.contains("model") ? out["model"] : none;
  gp << "set terminal pngcairo size 1100,800 font 'Sans,10'\nset output 'bode.png'\n"
     << "set datafile separator ','\nset termoption noenhanced\nset logscale x\nset grid xtics mxtics ytics\n"
     << "set key outside right top\nset rmargin 26\nset xtics " << log_tics(f_lo, f_hi) << "\nset mxtics 10\n"
     << "set xrange [" << f_lo << ":" << f_hi << "]\n"
     << "set multiplot layout 2,1 title \"Negative loop transmission -L and plant (controller divided out): measured vs model\\n"
     << "measured: crossover " << figure(out["crossover_hz"], " Hz") << ", phase margin "
     << figure(out["phase_margin_deg"], " deg") << ", gain margin " << figure(out["gain_margin_db"], " dB")
     << "   model: " << figure(model.value("crossover_hz", nlohmann::json()), " Hz") << ", "
     << figure(model.value("phase_margin_deg", nlohmann::json()), " deg") << ", "
     << figure(model.value("gain_margin_db", nlohmann::json()), " dB") << "\"\n";
  // The crossover (solid) and the phase crossover (dashed) in both panels.
  auto marks = [&] {
    if (out["crossover_hz"].is_number()) {
      gp << "set arrow 1 from " << out["crossover_hz"].get<double>() << ", graph 0 to " << out["crossover_hz"].get<double>()
         << ", graph 1 nohead lc rgb '#000000' lw 1.5\n";
    }
    if (out["phase_crossover_hz"].is_number()) {
      gp << "set arrow 2 from " << out["phase_crossover_hz"].get<double>() << ", graph 0 to "
         << out["phase_crossover_hz"].get<double>() << ", graph 1 nohead lc rgb '#000000' dt 2\n";
    }
  };
  marks();
  gp << "set ylabel 'magnitude (dB)'\n";
  if (out["crossover_hz"].is_number()) {
    gp << "set label 1 'crossover " << figure(out["crossover_hz"], " Hz") << "' at " << out["crossover_hz"].get<double>()
       << ", graph 0.92 offset 0.5,0\n";
  }
  if (out["phase_crossover_hz"].is_number()) {
    gp << "set label 2 'GM " << figure(out["gain_margin_db"], " dB") << "' at " << out["phase_crossover_hz"].get<double>()
       << ", graph 0.08 offset 0.5,0\n";
  }
  gp << "plot " << data << "2 with points pt 7 title '-L measured', " << data << "4 with lines title '-L model', "
     << data << "6 with points pt 6 title 'plant measured', " << data << "8 with lines title 'plant model', "
     << "0 with lines lc rgb '#808080' dt 3 title '0 dB'\n";
  gp << "unset label\nset ylabel 'phase (deg)'\nset xlabel 'frequency (Hz)'\n";
  std::string reference;
  if (out["crossover_hz"].is_number() && out["phase_margin_deg"].is_number()) {
    // The -180 deg line of this branch of the phase: the crossover's phase less the margin.
    const auto& points = out["points"];
    const double fc = out["crossover_hz"].get<double>();
    double phase_at_fc = points.front()["phase_deg"].get<double>();
    for (std::size_t i = 1; i < points.size(); ++i) {
      if (points[i]["f_hz"].get<double>() >= fc) {
        const double f0 = points[i - 1]["f_hz"], f1 = points[i]["f_hz"];
        const double u = std::log(fc / f0) / std::log(f1 / f0);
        phase_at_fc = points[i - 1]["phase_deg"].get<double>() + u * (points[i]["phase_deg"].get<double>() - points[i - 1]["phase_deg"].get<double>());
        break;
      }
    }
    const double minus_180 = phase_at_fc - out["phase_margin_deg"].get<double>();
    gp << "set arrow 3 from " << fc << ", " << minus_180 << " to " << fc << ", " << phase_at_fc
       << " heads size screen 0.006,90 lc rgb '#c00000' lw 2\n"
       << "set label 3 'PM " << figure(out["phase_margin_deg"], " deg") << "' at " << fc << ", "
       << 0.5 * (minus_180 + phase_at_fc) << " offset 0.8,0 tc rgb '#c00000'\n";
    char line[96];
    std::snprintf(line, sizeof line, ", %g with lines lc rgb '#808080' dt 3 title '%g deg'", minus_180, minus_180);
    reference = line;
  }
  gp << "plot " << data << "3 with points pt 7 title '-L measured', " << data << "5 with lines title '-L model', "
     << data << "7 with points pt 6 title 'plant measured', " << data << "9 with lines title 'plant model'" << reference << "\n"
     << "unset multiplot\n";
  return gp.str();
}

}  // namespace

std::string human_bode_summary(const nlohmann::json& b, const std::string& out_path) {
  auto num = [](const nlohmann::json& v, double scale, const char* unit) {
    if (v.is_null()) return std::string("n/a");
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g%s", v.get<double>() * scale, unit);
    return std::string(buf);
  };
  std::string o = "bode " + b["run"].get<std::string>() + ": " + std::to_string(b["points"].size()) + " frequencies\n";
  o += "  measured  crossover " + num(b["crossover_hz"], 1, " Hz") + ", phase margin " + num(b["phase_margin_deg"], 1, " deg") +
       ", gain margin " + num(b["gain_margin_db"], 1, " dB") + ", delay margin " + num(b["delay_margin_s"], 1e6, " us") + "\n";
  if (b.contains("model")) {
    const auto& m = b["model"];
    o += "  model     crossover " + num(m["crossover_hz"], 1, " Hz") + ", phase margin " + num(m["phase_margin_deg"], 1, " deg") +
         ", gain margin " + num(m["gain_margin_db"], 1, " dB") + ", delay margin " + num(m["delay_margin_s"], 1e6, " us") + "\n";
    o += "  worst difference from the model " + num(b["max_model_error_db"], 1, " dB") + ", " +
         num(b["max_model_error_deg"], 1, " deg") + " (model delay " + num(b["model_delay_s"], 1e6, " us") + ")\n";
    o += "  extra delay fitted to the phase " + num(b["fitted_extra_delay_s"], 1e6, " us");
    if (b.contains("measured_mean_latency_s")) o += ", measured mean loop latency " + num(b["measured_mean_latency_s"], 1e6, " us");
    o += "\n";
  }
  o += "  outputs   " + out_path + ", bode.csv, bode.png\n";
  return o;
}

nlohmann::json run_bode(const std::string& run_dir, const std::string& out_path) {
  const std::string config = run_dir + "/run_config.json";
  std::ifstream in(config);
  if (!in) throw ConfigError(run_dir + ": no run_config.json (not a run directory?)");
  const Scenario s = parse_scenario(nlohmann::json::parse(in), config);
  if (s.plant != PlantType::kBearing || !s.bearing.junction.enabled) {
    throw ConfigError(config + ": injection: the run has no stepped sine at the bearing's junction (see bearing_bode.yaml)");
  }
  const SamplesTable t = read_samples_csv(run_dir + "/samples.csv");
  const SampleColumn& v_i = t.column("probe_output_v");
  const SampleColumn& v_o = t.column("junction_output_v");
  const SampleColumn& i1 = t.column("coil1_current_commanded_a");
  const SampleColumn& i2 = t.column("coil2_current_commanded_a");
  const SampleColumn& counts = t.column("position_counts");
  const double T = 1.0 / s.sample_rate_hz;
  const double a = s.bearing.junction.input_gain;
  const double dac_a_per_v = s.bearing.amplifier.gain_a_per_v;
  const double adc_v_per_count = 2.0 * s.bearing.adc_range_v / std::pow(2.0, s.bearing.adc_bits);
  // The controller's output in D/A volts of the differential drive, its input in A/D volts.
  std::vector<double> u(t.rows()), y(t.rows());
  for (std::size_t k = 0; k < t.rows(); ++k) {
    u[k] = std::isnan(i1[k]) ? 0.0 : (i2[k] - i1[k]) / (2.0 * dac_a_per_v);
    y[k] = counts[k] * adc_v_per_count;
  }
  // A frequency whose segment saw the target at a pole face or the plant in
  // its safe state (a host stall in real time can cause either) measures
  // nothing about the loop: it is left out and listed.
  const SampleColumn& contact = t.column("contact");
  const SampleColumn& safe = t.column("safe_state");
  nlohmann::json excluded = nlohmann::json::array();
  std::vector<double> f;
  std::vector<Complex> loop, plant, controller;
  for (const SineSegment& g : s.bearing.junction.source.segments()) {
    if (g.end_sample > t.rows()) break;  // an interrupted run: the frequencies it reached
    bool broken = false;
    for (uint64_t k = g.first_sample; k < g.end_sample && !broken; ++k) broken = contact[k] != 0.0 || safe[k] != 0.0;
    if (broken) {
      excluded.push_back({{"f_hz", g.frequency_hz}, {"why", "contact or safe state during the segment"}});
      continue;
    }
    f.push_back(g.frequency_hz);
    const Complex Vi = dft(v_i, g.measure_first_sample, g.end_sample, g.frequency_hz, T);
    const Complex Vo = dft(v_o, g.measure_first_sample, g.end_sample, g.frequency_hz, T);
    const Complex U = dft(u, g.measure_first_sample, g.end_sample, g.frequency_hz, T);
    const Complex Y = dft(y, g.measure_first_sample, g.end_sample, g.frequency_hz, T);
    loop.push_back(-a * Vi / Vo);
    controller.push_back(-U / Y);  // u = C (r - y), r constant
    plant.push_back(loop.back() / controller.back());
  }
  if (f.empty()) throw ConfigError(run_dir + ": no frequency was measured (the run ended, or the loop broke, before the first)");

  const double delay_s = configured_delay_s(s);
  const BearingLoopModel model = bearing_loop_model(s, delay_s);
  std::vector<Complex> model_loop, model_plant;
  for (double fi : f) {
    model_plant.push_back(model.plant_response(2 * kPi * fi));
    if (model.controller) model_loop.push_back(model.loop_response(2 * kPi * fi));
  }
  nlohmann::json out;
  out["run"] = run_dir;
  out["points"] = to_points(f, loop, model.controller ? &model_loop : nullptr);
  out["excluded"] = excluded;
  out["plant_points"] = to_points(f, plant, &model_plant);
  const nlohmann::json mm = measured_margins(out["points"]);
  for (const auto& [k, v] : mm.items()) out[k] = v;
  out["model_delay_s"] = delay_s;
  out["model_plant_points"] = model_points(f, model_plant);
  if (model.controller) {
    out["model_points"] = model_points(f, model_loop);
    const design::Margins mg = design::margins([&](double w) { return model.loop_response(w); }, 2 * kPi * 1.0,
                                               kPi / T * 0.99);
    out["model"] = {{"crossover_hz", opt(mg.gain_crossover_rad_s, 1.0 / (2 * kPi))},
                    {"phase_margin_deg", opt(mg.phase_margin_deg)},
                    {"gain_margin_db", opt(mg.gain_margin_db)},
                    {"delay_margin_s", opt(mg.delay_margin_s)}};
    // The worst disagreement with the model over the sweep.
    double worst_db = 0.0, worst_deg = 0.0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      worst_db = std::max(worst_db, std::fabs(out["points"][i]["mag_db"].get<double>() - out["model_points"][i]["mag_db"].get<double>()));
      worst_deg = std::max(worst_deg, std::fabs(out["points"][i]["phase_deg"].get<double>() - out["model_points"][i]["phase_deg"].get<double>()));
    }
    out["max_model_error_db"] = worst_db;
    out["max_model_error_deg"] = worst_deg;
  }
  // The mean loop latency the plant measured: in real time the model's delay
  // leaves it out, and the extra phase should match it (to first order).
  if (t.index("latency_us") >= 0) {
    double sum = 0.0;
    std::size_t n = 0;
    for (double l : t.column("latency_us")) {
      if (!std::isnan(l)) sum += l, ++n;
    }
    if (n > 0) out["measured_mean_latency_s"] = sum / static_cast<double>(n) * 1e-6;
  }
  if (model.controller) {
    // The delay the model lacks, from each point's extra phase (-360 f tau):
    // the median weighted by f^2 (least squares would weight so, since a phase
    // error means less delay at a higher frequency), so that a point a host
    // stall corrupted does not move it.
    std::vector<std::pair<double, double>> taus;  // tau, weight
    double total = 0.0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const double extra = out["points"][i]["phase_deg"].get<double>() - out["model_points"][i]["phase_deg"].get<double>();
      taus.emplace_back(-extra / (360.0 * f[i]), f[i] * f[i]);
      total += f[i] * f[i];
    }
    std::sort(taus.begin(), taus.end());
    double acc = 0.0;
    for (const auto& [tau, weight] : taus) {
      acc += weight;
      if (acc >= 0.5 * total) {
        out["fitted_extra_delay_s"] = tau;
        break;
      }
    }
  }
  const std::string dir = std::filesystem::path(out_path).parent_path().string();
  const std::string base = dir.empty() ? std::string(".") : dir;
  std::ofstream csv(base + "/bode.csv");
  csv << "f_hz,mag_db,phase_deg,model_mag_db,model_phase_deg,plant_mag_db,plant_phase_deg,model_plant_mag_db,model_plant_phase_deg\n";
  for (std::size_t i = 0; i < f.size(); ++i) {
    auto cell = [&](const char* key, std::size_t j, const char* field) -> std::string {
      return out.contains(key) ? std::to_string(out[key][j][field].get<double>()) : std::string("");
    };
    csv << f[i] << "," << cell("points", i, "mag_db") << "," << cell("points", i, "phase_deg") << ","
        << cell("model_points", i, "mag_db") << "," << cell("model_points", i, "phase_deg") << ","
        << cell("plant_points", i, "mag_db") << "," << cell("plant_points", i, "phase_deg") << ","
        << cell("model_plant_points", i, "mag_db") << "," << cell("model_plant_points", i, "phase_deg") << "\n";
  }
  csv.close();
  {
    std::ofstream gp(base + "/bode.gp");
    gp << bode_script(out, f.front() * 0.8, f.back() * 1.25);
  }
  run_gnuplot(base + "/bode.gp", base + "/bode_plot.log");
  std::ofstream(out_path) << out.dump(2) << "\n";
  return out;
}

}  // namespace hilnet
