#include "analysis/stage_report.h"

#include "analysis/run_metrics.h"

#include <cmath>

namespace hilnet {

namespace {
const char* kAxes[6] = {"x", "y", "phi", "z", "theta", "psi"};
const char* kTruth[6] = {"x_true_m", "y_true_m", "phi_true_rad", "z_true_m", "theta_true_rad", "psi_true_rad"};
nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
std::string col(const SamplesTable& t, const std::string& name) { return std::to_string(t.index(name) + 1); }
}  // namespace

nlohmann::json stage_metrics(const SamplesTable& t, const Scenario& s) {
  const ReferenceSettings& ref = s.controller().reference;
  const auto& time = t.column("t_s");
  nlohmann::json out = nlohmann::json::object();
  for (int k = 0; k < ref.axis_step_count; ++k) {
    const auto& st = ref.axis_steps[static_cast<std::size_t>(k)];
    double next = time.empty() ? 0.0 : time.back() + 1.0 / s.sample_rate_hz;
    for (int j = 0; j < ref.axis_step_count; ++j) {
      const double at = ref.axis_steps[static_cast<std::size_t>(j)].at_s;
      if (at > st.at_s && at < next) next = at;
    }
    std::vector<double> ts, ys;
    double after = 0.0, peak_current = 0.0;
    std::array<double, 6> cross{};
    const auto& truth = t.column(kTruth[st.axis]);
    std::array<const SampleColumn*, 6> axes{};
    for (int a = 0; a < 6; ++a) axes[static_cast<std::size_t>(a)] = &t.column(kTruth[a]);
    std::vector<const SampleColumn*> currents;
    for (const char* m : {"m1", "m2", "m3"}) {
      for (const char* ph : {"a", "b", "c"}) currents.push_back(&t.column(std::string(m) + "_i" + ph + "_applied_a"));
    }
    for (std::size_t i = 0; i < time.size(); ++i) {
      if (time[i] >= next) break;
      if (time[i] < st.at_s - 0.05) continue;
      ts.push_back(time[i]);
      ys.push_back(truth[i]);
      if (time[i] < st.at_s) continue;
      if (time[i] >= st.at_s + 1.0) after = std::max(after, std::fabs(truth[i] - axis_reference(ref, st.axis, time[i])));
      for (int a = 0; a < 6; ++a) {
        const double e = (*axes[static_cast<std::size_t>(a)])[i] - axis_reference(ref, a, time[i]);
        if (a != st.axis) cross[static_cast<std::size_t>(a)] = std::max(cross[static_cast<std::size_t>(a)], std::fabs(e));
      }
      for (const auto* c : currents) {
        if (!std::isnan((*c)[i])) peak_current = std::max(peak_current, std::fabs((*c)[i]));
      }
    }
    ReferenceSettings step;
    step.kind = ReferenceSettings::Kind::kStep;
    step.initial_m = axis_reference(ref, st.axis, st.at_s - 1e-9);
    step.final_m = st.value;
    step.step_time_s = st.at_s;
    const StepMetrics m = step_metrics(ts, ys, step);
    nlohmann::json cross_axis = nlohmann::json::object();
    for (int a = 0; a < 6; ++a) {
      if (a != st.axis) cross_axis[kAxes[a]] = cross[a];
    }
    out[kAxes[st.axis]] = {{"step", st.value},
                           {"at_s", st.at_s},
                           {"error_after_1s", next >= st.at_s + 1.0 ? nlohmann::json(after) : nlohmann::json(nullptr)},
                           {"rise_time_s", opt(m.rise_time_s)},
                           {"settling_time_s", opt(m.settling_time_s)},
                           {"overshoot_pct", opt(m.overshoot_pct)},
                           {"peak_phase_current_a", peak_current},
                           {"cross_axis", cross_axis}};
  }
  return out;
}

nlohmann::json stage_plots(const SamplesTable& t, std::ostream& gp) {
  const std::string csv = "'samples.csv' every ::1 using " + col(t, "t_s") + ":";
  gp << "set output 'stage_axes.png'\nset multiplot layout 2,1 title 'Maglev stage: the six DOFs (true)'\n"
     << "set xlabel 'time [s]'\nset ylabel 'displacement [um]'\nplot ";
  const char* lin[3] = {"x_true_m", "y_true_m", "z_true_m"};
  for (int i = 0; i < 3; ++i) gp << (i ? ", " : "") << csv << "($" << col(t, lin[i]) << "*1e6) with lines title '" << lin[i][0] << "'";
  gp << "\nset ylabel 'rotation [urad]'\nplot ";
  const char* rot[3] = {"phi_true_rad", "theta_true_rad", "psi_true_rad"};
  const char* rot_name[3] = {"phi", "theta", "psi"};
  for (int i = 0; i < 3; ++i) gp << (i ? ", " : "") << csv << "($" << col(t, rot[i]) << "*1e6) with lines title '" << rot_name[i] << "'";
  gp << "\nunset multiplot\n";
  // Nine currents: one panel per motor, its three phases in three colours
  // that are the same in every panel.
  gp << "set output 'phase_currents.png'\nset terminal pngcairo size 900,900 font 'Sans,10'\n"
     << "set multiplot layout 3,1 title 'Phase currents applied (D/A), per motor'\nset ylabel 'current [A]'\nunset xlabel\nset key outside right top\n";
  const char* colour[3] = {"#1f77b4", "#d62728", "#2ca02c"};
  int motor_index = 0;
  for (const char* m : {"m1", "m2", "m3"}) {
    if (++motor_index == 3) gp << "set xlabel 'time [s]'\n";
    gp << "set title 'motor " << m << "'\nplot ";
    int phase_index = 0;
    for (const char* ph : {"a", "b", "c"}) {
      const std::string c = std::string(m) + "_i" + ph + "_applied_a";
      gp << (phase_index ? ", " : "") << csv << col(t, c) << " with lines lc rgb '" << colour[phase_index] << "' title 'phase " << ph << "'";
      ++phase_index;
    }
    gp << "\n";
  }
  gp << "unset multiplot\nset terminal pngcairo size 900,540 font 'Sans,10'\nunset title\nset key top right\n";
  return {"stage_axes.png", "phase_currents.png"};
}

}  // namespace hilnet
