#include "analysis/stepper_report.h"

#include <cmath>

namespace hilnet {

namespace {
constexpr double kSpecRms_m = 10e-9;  // thesis §7.1: 10 nm RMS in each exposure window

std::string col(const SamplesTable& t, const std::string& name) { return std::to_string(t.index(name) + 1); }

double max_abs(std::span<const double> v) {
  double m = 0.0;
  for (double x : v) {
    if (!std::isnan(x)) m = std::max(m, std::fabs(x));
  }
  return m;
}
// When |v| is first at its largest (0 for no sample).
double time_of_max_abs(std::span<const double> time, std::span<const double> v) {
  double m = -1.0, at = 0.0;
  for (std::size_t i = 0; i < v.size() && i < time.size(); ++i) {
    if (!std::isnan(v[i]) && std::fabs(v[i]) > m) {
      m = std::fabs(v[i]);
      at = time[i];
    }
  }
  return at;
}
}  // namespace

nlohmann::json stepper_metrics(const SamplesTable& t, const Scenario& s) {
  const auto& time = t.column("t_s");
  const auto& y2_true = t.column("y2_true_m");
  const auto& y2_meas = t.column("y2_m");
  const double end_s = time.empty() ? 0.0 : time.back() + 1.0 / s.sample_rate_hz;
  nlohmann::json per_window = nlohmann::json::array(), per_window_measured = nlohmann::json::array();
  nlohmann::json windows = nlohmann::json::array();  // [start_s, end_s] of each window judged
  double worst = 0.0, worst_measured = 0.0;
  bool every_window_sampled = true;  // a window shorter than a period may hold no sample
  for (const TimeWindow& w : exposure_windows(s.controller().reference)) {
    if (w.end_s > end_s + 1e-9) break;  // only whole windows count
    double sum = 0.0, sum_measured = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < time.size(); ++i) {
      if (time[i] < w.start_s - 1e-12 || time[i] >= w.end_s - 1e-12) continue;
      const double r = reference_at(s.controller().reference, time[i]);
      sum += (y2_true[i] - r) * (y2_true[i] - r);
      sum_measured += (y2_meas[i] - r) * (y2_meas[i] - r);
      ++n;
    }
    every_window_sampled = every_window_sampled && n > 0;
    const double rms = n ? std::sqrt(sum / static_cast<double>(n)) : NAN;
    const double rms_measured = n ? std::sqrt(sum_measured / static_cast<double>(n)) : NAN;
    per_window.push_back(rms);
    per_window_measured.push_back(rms_measured);
    windows.push_back({w.start_s, w.end_s});
    worst = std::max(worst, rms);
    worst_measured = std::max(worst_measured, rms_measured);
  }
  // Saturation: an actuator at its limit (the controller may clamp before the plant does).
  const auto& f1a = t.column("f1_applied_n");
  const auto& f2a = t.column("f2_applied_n");
  const auto at_limit = [](double f, double limit) { return !std::isnan(f) && std::fabs(f) >= limit * (1 - 1e-12); };
  std::size_t saturated = 0;
  for (std::size_t i = 0; i < time.size(); ++i) {
    if (at_limit(f1a[i], s.stepper.f1_limit_n) || at_limit(f2a[i], s.stepper.f2_limit_n)) ++saturated;
  }
  // Friction reversals: the coarse stage's velocity changing sign (rests skipped).
  const auto& q4 = t.column("q4_true_m_per_s");
  int reversals = 0, last_sign = 0;
  for (double v : q4) {
    const int sign = v > 0 ? 1 : v < 0 ? -1 : 0;
    if (sign != 0 && last_sign != 0 && sign != last_sign) ++reversals;
    if (sign != 0) last_sign = sign;
  }
  const bool whole = !per_window.empty() && every_window_sampled;
  return {{"exposure_rms_m", whole ? nlohmann::json(worst) : nlohmann::json(nullptr)},
          {"exposure_rms_per_window_m", per_window},
          {"exposure_windows_s", windows},
          {"exposure_rms_measured_m", whole ? nlohmann::json(worst_measured) : nlohmann::json(nullptr)},
          {"exposure_rms_measured_per_window_m", per_window_measured},
          {"spec_rms_m", kSpecRms_m},
          {"spec_met", whole && worst < kSpecRms_m},
          {"max_abs_y1_m", max_abs(t.column("y1_true_m"))},
          {"y1_limit_m", s.stepper.y1_limit_m},
          {"peak_f1_n", max_abs(f1a)},
          {"peak_f2_n", max_abs(f2a)},
          {"peak_f1_t_s", time_of_max_abs(time, f1a)},
          {"peak_f2_t_s", time_of_max_abs(time, f2a)},
          {"saturated_time_s", static_cast<double>(saturated) / s.sample_rate_hz},
          {"friction_reversals", reversals}};
}

nlohmann::json stepper_plots(const SamplesTable& t, const Scenario& s, std::ostream& gp) {
  // The LQG sends its estimates as signals (thesis Figs. 8-14 to 8-18).
  const bool estimator_signals = s.controller().type == "lqg";
  const std::string csv = "'samples.csv' every ::1 using " + col(t, "t_s") + ":";
  const std::string err = "(($" + col(t, "y2_true_m") + "-$" + col(t, "reference_y2_m") + ")";
  gp << "set output 'y2.png'\nset title 'Mirror position y2 and its reference'\n"
     << "set xlabel 'time [s]'\nset ylabel 'y2 [mm]'\nplot " << csv << "($" << col(t, "reference_y2_m")
     << "*1e3) with lines lw 2 title 'reference', " << csv << "($" << col(t, "y2_true_m")
     << "*1e3) with lines title 'y2'\n";
  gp << "set output 'y2_error.png'\nset title 'y2 error, whole run'\nset ylabel 'error [um]'\nplot "
     << csv << err << "*1e6) with lines title 'y2 - reference'\n";
  // The exposure error on its own scale: the windows shaded, the y range
  // from the largest error inside them (never less than twice the spec), so
  // an error that fails the spec is in view; the moves between run off it.
  const auto& time = t.column("t_s");
  const auto& y2_true = t.column("y2_true_m");
  const double end_s = time.empty() ? 0.0 : time.back() + 1.0 / s.sample_rate_hz;
  double worst_in_windows_m = 0.0;
  int windows = 0;
  gp << "set output 'y2_error_exposure.png'\n";
  for (const TimeWindow& w : exposure_windows(s.controller().reference)) {
    if (w.end_s > end_s + 1e-9) break;  // as stepper_metrics: only whole windows
    gp << "set object " << 100 + windows++ << " rect from " << w.start_s << ", graph 0 to " << w.end_s
       << ", graph 1 fc rgb '#d8e8f8' fs solid 1.0 noborder behind\n";
    for (std::size_t i = 0; i < time.size(); ++i) {
      if (time[i] < w.start_s - 1e-12 || time[i] >= w.end_s - 1e-12 || std::isnan(y2_true[i])) continue;
      worst_in_windows_m = std::max(worst_in_windows_m, std::fabs(y2_true[i] - reference_at(s.controller().reference, time[i])));
    }
  }
  const double range_nm = std::ceil(std::max(2.0 * kSpecRms_m, 1.2 * worst_in_windows_m) * 1e9);
  gp << "set key below\nset title 'y2 error in the " << windows << " exposure windows (shaded); largest |error| in them "
     << std::lround(worst_in_windows_m * 1e9) << " nm'\n"
     << "set ylabel 'error [nm]'\nset yrange [" << -range_nm << ":" << range_nm << "]\nplot " << csv << err
     << "*1e9) with lines title 'y2 - reference (true)', " << csv << "(($" << col(t, "y2_m") << "-$" << col(t, "reference_y2_m")
     << ")*1e9) with lines title 'measured (2.5 nm steps)', " << kSpecRms_m * 1e9 << " with lines dt 2 lc rgb '#606060' title '+-"
     << kSpecRms_m * 1e9 << " nm (the spec is an RMS per window)', " << -kSpecRms_m * 1e9
     << " with lines dt 2 lc rgb '#606060' notitle\n"
     << "set yrange [*:*]\nset key top right\n";
  for (int i = 0; i < windows; ++i) gp << "unset object " << 100 + i << "\n";
  gp << "set output 'y1.png'\nset title 'Fine-stage excursion y1 (limit 200 um)'\nset ylabel 'y1 [um]'\nplot "
     << csv << "($" << col(t, "y1_true_m") << "*1e6) with lines title 'y1 (true)', " << csv << "($" << col(t, "y1_m")
     << "*1e6) with lines title 'y1 (LVDT, 25 nm)'\n";
  gp << "set output 'forces.png'\nset title 'Forces applied (limits 200 N and 50 N)'\nset ylabel 'force [N]'\nplot "
     << csv << col(t, "f1_applied_n") << " with lines title 'F1', " << csv << col(t, "f2_applied_n")
     << " with lines title 'F2'\n";
  nlohmann::json names = {"y2.png", "y2_error.png", "y2_error_exposure.png", "y1.png", "forces.png"};
  if (estimator_signals) {
    // The LQG sends its estimates of q3, q4, q5, q7 as signals 0-3 (thesis Figs. 8-14 to 8-18).
    gp << "set output 'estimation_errors.png'\nset title 'Estimation errors of the current estimator'\n"
       << "set ylabel 'error [nm], [um/s]'\nplot ";
    const char* truth[] = {"q3_true_m", "q4_true_m_per_s", "q5_true_m", "q7_true_m"};
    const char* label[] = {"q3 [nm]", "q4 [um/s]", "q5 [nm]", "q7 [nm]"};
    const char* scale[] = {"1e9", "1e6", "1e9", "1e9"};
    for (int i = 0; i < 4; ++i) {
      gp << (i ? ", " : "") << csv << "(($" << col(t, "controller_signal_" + std::to_string(i)) << "-$"
         << col(t, truth[i]) << ")*" << scale[i] << ") with lines title '" << label[i] << "'";
    }
    gp << "\n";
    names.push_back("estimation_errors.png");
  }
  return names;
}

}  // namespace hilnet
