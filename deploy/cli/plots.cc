#include "deploy/cli/plots.h"

#include "analysis/stage_report.h"
#include "analysis/stepper_report.h"
#include "common/percentile.h"
#include "common/untrusted_text.h"
#include "deploy/cli/process_runner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hilnet {

namespace {
std::string col(const SamplesTable& t, const std::string& name) { return std::to_string(t.index(name) + 1); }
}  // namespace

namespace {

// Bearing: the target's position over the run and around the step, and the coil currents.
nlohmann::json bearing_plots(const SamplesTable& t, std::ostream& gp) {
  // The step response is shown around the first change of the reference; the
  // whole run goes to position.png.
  const auto& t_s = t.column("t_s");
  const auto& ref = t.column("reference_position_m");
  double t_step = -1.0;
  for (std::size_t i = 1; i < ref.size(); ++i) {
    if (!std::isnan(ref[i]) && !std::isnan(ref[i - 1]) && ref[i] != ref[i - 1]) {
      t_step = t_s[i];
      break;
    }
  }
  const std::string position_plot =
      "'samples.csv' every ::1 using " + col(t, "t_s") + ":($" + col(t, "reference_position_m") +
      "*1e6) with lines lw 2 title 'reference', '' every ::1 using " + col(t, "t_s") + ":($" + col(t, "position_m") +
      "*1e6) with lines title 'position (A/D)', '' every ::1 using " + col(t, "t_s") + ":($" +
      col(t, "true_position_m") + "*1e6) with lines dt 2 title 'true position'\n";
  gp << "set output 'position.png'\n"
     << "set title 'Target position over the run'\nset xlabel 'time [s]'\nset ylabel 'position [um]'\nplot "
     << position_plot;
  gp << "set output 'step_response.png'\n"
     << "set title 'Step response: target position (A/D reading) and reference'\n";
  // A ring log (log.keep_last_s) may no longer hold the step: then the whole window.
  const bool step_logged = t_step >= 0 && t.rows() > 0 && t.column("t_s").front() <= t_step;
  if (step_logged) gp << "set xrange [" << t_step - 0.005 << ":" << t_step + 0.08 << "]\n";
  gp << "plot " << position_plot << "set xrange [*:*]\n";
  gp << "set output 'currents.png'\n"
     << "set title 'Coil currents applied (D/A)'\nset xlabel 'time [s]'\nset ylabel 'current [A]'\n"
     << "plot 'samples.csv' every ::1 using " << col(t, "t_s") << ":"
     << col(t, "coil1_current_applied_a") << " with lines title 'coil 1', '' every ::1 using " << col(t, "t_s")
     << ":" << col(t, "coil2_current_applied_a") << " with lines title 'coil 2'\n";
  return {"step_response.png", "position.png", "currents.png"};
}

// A plant hilnet knows nothing of: each measured channel (A/D reading) with
// its reference, one plot each, and every command as applied (D/A), from
// the columns samples.csv names after the plant's descriptor.
nlohmann::json channel_plots(const SamplesTable& t, std::ostream& gp) {
  nlohmann::json names = nlohmann::json::array();
  gp << "set termoption noenhanced\n";  // column names as written: an underscore is not a subscript
  const std::string prefix = "reference_";
  for (const std::string& column : t.names) {
    if (column.rfind(prefix, 0) != 0) continue;
    const std::string measured = column.substr(prefix.size());
    if (t.index(measured) < 0) continue;
    const std::string file = measured + ".png";
    gp << "set output " << gnuplot_text("./" + file) << "\n"  // "./": never read as a '|' pipe
       << "set title " << gnuplot_text("Measured " + measured + " (A/D reading) and its reference") << "\nset xlabel 'time [s]'\nset ylabel "
       << gnuplot_text(measured) << "\nplot 'samples.csv' every ::1 using " << col(t, "t_s") << ":" << col(t, column)
       << " with lines lw 2 title 'reference', '' every ::1 using " << col(t, "t_s") << ":" << col(t, measured)
       << " with lines title 'measured'\n";
    names.push_back(file);
  }
  std::string commands;
  for (const std::string& column : t.names) {
    if (column.find("_applied_") == std::string::npos) continue;
    commands += std::string(commands.empty() ? "'samples.csv'" : ", ''") + " every ::1 using " + col(t, "t_s") + ":" +
                col(t, column) + " with lines title " + gnuplot_text(column);
  }
  if (!commands.empty()) {
    gp << "set output 'commands.png'\n"
       << "set title 'Commands applied (D/A)'\nset xlabel 'time [s]'\nset ylabel 'command (SI)'\nplot " << commands << "\n";
    names.push_back("commands.png");
  }
  gp << "set termoption enhanced\n";
  return names;
}

}  // namespace

nlohmann::json write_plots(const SamplesTable& t, const std::string& dir, const Scenario& s) {
  const std::string script_path = dir + "/plots.gp";
  std::ofstream gp(script_path);
  gp << "set datafile separator ','\nset terminal pngcairo size 900,540 font 'Sans,10'\nset grid\n"
     << "set key top right\n";
  nlohmann::json names;
  switch (s.plant) {
    case PlantType::kBearing: names = bearing_plots(t, gp); break;
    case PlantType::kStepper: names = stepper_plots(t, s, gp); break;
    case PlantType::kStage: names = stage_plots(t, gp); break;
    case PlantType::kPlugin: names = channel_plots(t, gp); break;
  }
  // Latency histogram: about 60 bins from the smallest latency to the 99.9th
  // percentile, log counts. A lockstep run has one latency (d): then one bar,
  // centred in a window a few bins wide, and a y range that holds it.
  std::vector<double> lat;
  for (double v : t.column("latency_us")) {
    if (!std::isnan(v)) lat.push_back(v);
  }
  const double low = lat.empty() ? 0.0 : *std::min_element(lat.begin(), lat.end());
  const double top = lat.empty() ? 100.0 : percentile(lat, 0.999);
  const double bin = std::max(1.0, std::ceil((top - low) / 60.0));
  const double x_from = std::max(0.0, bin * std::floor(low / bin) - 3 * bin), x_to = top + 4 * bin;
  // A log-count axis from below 1 to twice the samples counted.
  auto counts_range = [](std::size_t samples) {
    return "set yrange [0.8:" + std::to_string(std::max<std::size_t>(samples, 1) * 2) + "]\n";
  };
  gp << "set output 'latency_histogram.png'\n"
     << "set title 'Loop latency t_{applied} - t_k (plant clock), " << lat.size() << " samples'\n"
     << "set xlabel 'latency [us]'\nset ylabel 'samples'\nset style fill solid 0.6\nset logscale y\n" << counts_range(lat.size())
     << "set boxwidth " << bin << " absolute\n"  // a bar as wide as its bin, even when it is the only one
     << "set xrange [" << x_from << ":" << x_to << "]\nbin(x)=" << bin << "*floor(x/" << bin << ")+" << bin / 2 << "\n"
     << "plot 'samples.csv' every ::1 using (bin($" << col(t, "latency_us")
     << ")):(1.0) smooth freq with boxes title 'bin " << bin << " us'\nunset logscale y\nset xrange [*:*]\nset yrange [*:*]\n";
  gp << "set output 'publish_lag_histogram.png'\n"
     << "set title 'Sampling lag: measurement published after t_k (plant clock)'\nset xlabel 'lag [us]'\n"
     << "set ylabel 'samples'\nset logscale y\n" << counts_range(t.rows())
     << "set xrange [0:" << (top + 2 * bin) << "]\n"
     << "plot 'samples.csv' every ::1 using (bin($" << col(t, "publish_lag_us")
     << ")):(1.0) smooth freq with boxes title 'bin " << bin << " us'\nunset logscale y\nset xrange [*:*]\nset yrange [*:*]\n";
  gp.close();
  if (!run_gnuplot(script_path, dir + "/plots.log")) return nlohmann::json::array();
  names.push_back("latency_histogram.png");
  names.push_back("publish_lag_histogram.png");
  return names;
}

std::string gnuplot_text(const std::string& text) { return untrusted::for_gnuplot(text); }

bool run_gnuplot(const std::string& script_path, const std::string& log_path) {
  const std::filesystem::path script(script_path);
  const std::string dir = script.parent_path().empty() ? "." : script.parent_path().string();
  if (run_program({"gnuplot", script.filename().string()}, log_path, 300.0, dir) == 0) return true;
  std::fprintf(stderr, "hilnet: warning: gnuplot failed, see %s\n", log_path.c_str());
  return false;
}

}  // namespace hilnet
