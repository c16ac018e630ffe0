#include "controller_client/controller_config.h"

#include "common/yaml_json.h"
#include "controller_client/law_registry.h"

#include <Eigen/Dense>

#include <algorithm>
#include <stdexcept>

namespace hilnet {

void parse_sliding(ConfigNode& n, ControllerSettings& s) {
  SlidingParams& p = s.bearing.sliding;
  const std::string variant =
      n.required_text("variant", {"mass", "mass_actuator_inside", "mass_actuator_outside"});
  p.variant = variant == "mass" ? SlidingParams::Variant::kMass
              : variant == "mass_actuator_inside" ? SlidingParams::Variant::kMassActuatorInside
                                                  : SlidingParams::Variant::kMassActuatorOutside;
  p.velocity = n.text("velocity_estimate", "two_sample_mean", {"backward_difference", "two_sample_mean"}) ==
                       "backward_difference"
                   ? SlidingParams::Velocity::kBackwardDifference
                   : SlidingParams::Velocity::kTwoSampleMean;
  p.lambda_rad_s = n.required_number("lambda_rad_s", 1e-3, 1e6);
  p.eta_m_per_s2 = n.number("eta_m_per_s2", p.eta_m_per_s2, 1e-6, 1e6);
  p.mass_min_kg = n.number("mass_min_kg", p.mass_min_kg, 1e-3, 1e3);
  p.mass_max_kg = n.number("mass_max_kg", p.mass_max_kg, 1e-3, 1e3);
  p.actuator_constant_n_m2_per_a2 = n.number("actuator_constant_n_m2_per_a2", p.actuator_constant_n_m2_per_a2, 1e-9, 1e-3);
  p.actuator_constant_min = n.number("actuator_constant_min_n_m2_per_a2", p.actuator_constant_min, 1e-9, 1e-3);
  p.actuator_constant_max = n.number("actuator_constant_max_n_m2_per_a2", p.actuator_constant_max, 1e-9, 1e-3);
  p.disturbance_estimate_n = n.number("disturbance_estimate_n", p.disturbance_estimate_n, -1e4, 1e4);
  p.disturbance_bound_n = n.number("disturbance_bound_n", p.disturbance_bound_n, 0, 1e4);
  p.permeability_offset_m = n.number("permeability_offset_m", p.permeability_offset_m, 0, 1e-2);
  p.nominal_gap_m = n.number("nominal_gap_m", p.nominal_gap_m, 1e-6, 1e-2);
  p.allow_lambda_above_sampling_bound = n.boolean("allow_lambda_above_sampling_bound", false);
  p.sample_period_s = 1.0 / s.sample_rate_hz;
  n.finish();
  try {
    SlidingController check(p);  // the bounds on lambda and the parameter checks, before anything starts
  } catch (const std::invalid_argument& e) {
    throw ConfigError(n.file() + ": " + e.what());
  }
}

namespace {

LeadLagParams parse_loop(ConfigNode n) {
  LeadLagParams p;
  p.gain = n.required_number("gain", -1e12, 1e12);
  if (p.gain == 0.0) n.fail("gain", "must be non-zero");
  p.lag_zero = n.required_number("lag_zero", -0.999999, 0.999999);
  p.lead_zero = n.required_number("lead_zero", -0.999999, 0.999999);
  p.lead_pole = n.required_number("lead_pole", -0.999999, 0.999999);
  p.output_limit = n.required_number("output_limit", 1e-12, 1e12);
  n.finish();
  return p;
}

// Which measurement channel, by name, among the plant's (stepper: y1, y2).
std::size_t channel_index(ConfigNode& n, const std::string& key, const std::vector<std::string>& names) {
  const std::string name = n.required_text(key, names);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  return 0;
}

}  // namespace

void parse_mimo_lead_lag(ConfigNode& n, ControllerSettings& s) {
  MimoLeadLagParams& p = s.mimo;
  p.reference_channel = channel_index(n, "reference_channel", {"y1", "y2"});
  const std::size_t n_loops = static_cast<std::size_t>(n.integer("loops", 2, 1, 16));
  const std::size_t n_meas = static_cast<std::size_t>(n.integer("measurements", 2, 1, 16));
  const std::size_t n_cmd = static_cast<std::size_t>(n.integer("commands", 2, 1, 16));
  p.output_transform = n.matrix("output_transform", n_loops, n_meas);
  if (n.has("input_transform") == n.has("input_transform_inverse")) {
    n.fail("input_transform", "give exactly one of input_transform and input_transform_inverse");
  }
  if (n.has("input_transform")) {
    p.input_transform = n.matrix("input_transform", n_cmd, n_loops);
  } else {
    // Ti is often the inverse of a matrix one writes down (thesis (7.28)-(7.29)).
    const auto inv = n.matrix("input_transform_inverse", n_loops, n_cmd);
    Eigen::MatrixXd M(static_cast<Eigen::Index>(n_loops), static_cast<Eigen::Index>(n_cmd));
    for (std::size_t i = 0; i < n_loops; ++i) {
      for (std::size_t j = 0; j < n_cmd; ++j) M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = inv[i][j];
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
    if (n_loops != n_cmd || !lu.isInvertible()) n.fail("input_transform_inverse", "must be square and invertible");
    const Eigen::MatrixXd Ti = lu.inverse();
    p.input_transform.assign(n_cmd, std::vector<double>(n_loops));
    for (std::size_t i = 0; i < n_cmd; ++i) {
      for (std::size_t j = 0; j < n_loops; ++j) p.input_transform[i][j] = Ti(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
    }
  }
  if (n.has("loop")) {
    // One compensator for every loop (the thesis uses the same (7.38)-(7.39) on both).
    p.loops.assign(n_loops, parse_loop(n.child("loop")));
  } else {
    n.fail("loop", "missing: the per-loop lead-lag (gain, lag_zero, lead_zero, lead_pole, output_limit)");
  }
  n.finish();
  for (const auto& l : p.loops) {
    try {
      LeadLag check(l);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(n.file() + ": loop: " + e.what());
    }
  }
}

design::StepperMechanics parse_mechanics(ConfigNode n) {
  design::StepperMechanics m;
  m.m1_kg = n.number("m1_kg", m.m1_kg, 1e-3, 1e6);
  m.m2_kg = n.number("m2_kg", m.m2_kg, 1e-3, 1e6);
  m.m3_kg = n.number("m3_kg", m.m3_kg, 1e-3, 1e6);
  m.m4_kg = n.number("m4_kg", m.m4_kg, 1e-3, 1e6);
  m.k1_n_per_m = n.number("k1_n_per_m", m.k1_n_per_m, 0, 1e12);
  m.k3_n_per_m = n.number("k3_n_per_m", m.k3_n_per_m, 0, 1e12);
  m.k4_n_per_m = n.number("k4_n_per_m", m.k4_n_per_m, 0, 1e12);
  m.b1_n_s_per_m = n.number("b1_n_s_per_m", m.b1_n_s_per_m, 0, 1e9);
  m.b3_n_s_per_m = n.number("b3_n_s_per_m", m.b3_n_s_per_m, 0, 1e9);
  m.b4_n_s_per_m = n.number("b4_n_s_per_m", m.b4_n_s_per_m, 0, 1e9);
  n.finish();
  return m;
}

void parse_lqg(ConfigNode& n, ControllerSettings& s) {
  LqgParams& p = s.lqg;
  p.mechanics = parse_mechanics(n.child("model"));
  p.q_diag = n.numbers("q_diag", {});
  p.r_diag = n.numbers("r_diag", {});
  p.integrated_state = static_cast<std::size_t>(n.integer("integrated_state", 2, 0, 15));
  p.integrate_measured_output = n.boolean("integrate_measured_output", p.integrate_measured_output);
  p.lambda = n.matrix("lambda", 8, 2);
  p.qe_diag = n.numbers("qe_diag", {});
  p.re_diag = n.numbers("re_diag", {});
  p.reference_channel = channel_index(n, "reference_channel", {"y1", "y2"});
  p.position_state = static_cast<std::size_t>(n.integer("position_state", 2, 0, 15));
  p.reference_gain = n.number("reference_gain", p.reference_gain, -1e6, 1e6);
  p.velocity_reference = n.boolean("velocity_reference", p.velocity_reference);
  n.finish();  // the design itself runs where the law is built (hilnet check builds every law once)
}

void parse_stage_control(ConfigNode& n, ControllerSettings& s) {
  StageControlParams& p = s.stage;
  ConfigNode model = n.child("model");
  StageModel& m = p.model;
  m.mass_kg = model.number("mass_kg", m.mass_kg, 1e-3, 1e4);
  m.izz_kg_m2 = model.number("izz_kg_m2", m.izz_kg_m2, 1e-6, 1e3);
  m.ixx_kg_m2 = model.number("ixx_kg_m2", m.ixx_kg_m2, 1e-6, 1e3);
  m.iyy_kg_m2 = model.number("iyy_kg_m2", m.iyy_kg_m2, 1e-6, 1e3);
  m.kz_n_per_m = model.number("kz_n_per_m", m.kz_n_per_m, 0, 1e10);
  m.ktheta_n_m_per_rad = model.number("ktheta_n_m_per_rad", m.ktheta_n_m_per_rad, 0, 1e8);
  m.kpsi_n_m_per_rad = model.number("kpsi_n_m_per_rad", m.kpsi_n_m_per_rad, 0, 1e8);
  m.force_constant_n_per_a = model.number("force_constant_n_per_a", m.force_constant_n_per_a, 1e-3, 1e4);
  model.finish();
  p.q_horizontal = n.numbers("q_horizontal", p.q_horizontal);
  p.r_horizontal = n.numbers("r_horizontal", p.r_horizontal);
  p.q_vertical = n.numbers("q_vertical", {});
  p.r_vertical = n.numbers("r_vertical", p.r_vertical);
  p.process_noise_vertical = n.numbers("process_noise_vertical", {});
  p.measurement_noise_vertical = n.numbers("measurement_noise_vertical", {});
  p.gap_compensation = n.boolean("gap_compensation", p.gap_compensation);
  n.finish();  // the design itself runs where the law is built (hilnet check builds every law once)
}

void parse_bearing_lead_lag(ConfigNode& n, ControllerSettings& s) {
  LeadLagParams& p = s.bearing.lead_lag;
  p.gain = n.required_number("gain", -1e6, 1e6);
  if (p.gain == 0.0) n.fail("gain", "must be non-zero");
  p.lag_zero = n.required_number("lag_zero", -0.999999, 0.999999);
  p.lead_zero = n.required_number("lead_zero", -0.999999, 0.999999);
  p.lead_pole = n.required_number("lead_pole", -0.999999, 0.999999);
  if (s.type == "lead_lag") {
    p.output_limit = n.number("output_limit_v", p.output_limit, 1e-6, 1e3);
  } else {
    // v is an acceleration; its clamp is the anti-windup limit.
    p.output_limit = n.required_number("output_limit_m_per_s2", 1e-3, 1e6);
    BearingModel& m = s.bearing.model;
    ConfigNode model = n.child("model");
    m.mass_kg = model.required_number("mass_kg", 1e-3, 1e3);
    m.actuator1_constant_n_m2_per_a2 = model.required_number("actuator1_constant_n_m2_per_a2", 1e-9, 1e-3);
    m.actuator2_constant_n_m2_per_a2 = model.required_number("actuator2_constant_n_m2_per_a2", 1e-9, 1e-3);
    m.permeability_offset_m = model.required_number("permeability_offset_m", 0, 1e-2);
    m.nominal_gap_m = model.required_number("nominal_gap_m", 1e-6, 1e-2);
    model.finish();
  }
  n.finish();
  try {
    LeadLag check(p);  // the controller's own checks, before anything starts
  } catch (const std::invalid_argument& e) {
    throw ConfigError(n.file() + ": " + e.what());
  }
}

void parse_controller_params(ConfigNode n, ControllerSettings& s) {
  s.type = n.required_text("type", law_type_names());
  s.name = n.required_text("name");
  s.file = n.file();
  n.text("source", "");
  s.sample_rate_hz = n.required_number("sample_rate_hz", 1, 1e6);
  law_kind(s.type).parse(n, s);
}

std::string tuning_problem(const nlohmann::json& params, const std::string& key) {
  // Parts of plain names only: "a.", ".a" or "a..b" would name another key
  // to the dotted-key helpers than the one checked here.
  std::vector<std::string> parts;
  std::size_t from = 0;
  while (true) {
    const std::size_t dot = key.find('.', from);
    parts.push_back(key.substr(from, dot == std::string::npos ? std::string::npos : dot - from));
    if (dot == std::string::npos) break;
    from = dot + 1;
  }
  for (const auto& part : parts) {
    const bool plain = !part.empty() && std::all_of(part.begin(), part.end(), [](char c) {
      return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    });
    if (!plain) return "not a parameter name";
  }
  // What the law is, and which code runs it, stay as they are.
  for (const char* fixed : {"type", "name", "sample_rate_hz", "library", "module", "class", "source"}) {
    if (parts.front() == fixed) return "cannot change while running";
  }
  if (!has_dotted(params, key)) return "no such parameter";
  const nlohmann::json* at = &params;
  for (const auto& part : parts) at = &(*at)[part];
  if (!at->is_number() && !at->is_boolean()) return "not a number: only numbers and booleans are tuned";
  return "";
}

ReferenceSettings parse_reference(ConfigNode n) {
  ReferenceSettings r;
  const std::string type = n.text("type", "step", {"step", "sine", "cubic_steps", "axis_steps"});
  r.kind = type == "step"          ? ReferenceSettings::Kind::kStep
           : type == "sine"        ? ReferenceSettings::Kind::kSine
           : type == "cubic_steps" ? ReferenceSettings::Kind::kCubicSteps
                                   : ReferenceSettings::Kind::kAxisSteps;
  if (const nlohmann::json* steps = n.raw("axis_steps"); steps != nullptr) {
    // [[axis, at_s, value], ...] with axis one of x, y, phi, z, theta, psi.
    const std::vector<std::string> axes{"x", "y", "phi", "z", "theta", "psi"};
    if (!steps->is_array() || steps->size() > r.axis_steps.size()) n.fail("axis_steps", "expected a list of at most 16 [axis, at_s, value]");
    for (const auto& e : *steps) {
      if (!e.is_array() || e.size() != 3 || !e[0].is_string() || !e[1].is_number() || !e[2].is_number()) {
        n.fail("axis_steps", "each step is [axis, at_s, value], got " + e.dump());
      }
      const auto it = std::find(axes.begin(), axes.end(), e[0].get<std::string>());
      if (it == axes.end()) n.fail("axis_steps", "unknown axis '" + e[0].get<std::string>() + "' (x, y, phi, z, theta, psi)");
      r.axis_steps[static_cast<std::size_t>(r.axis_step_count++)] = {static_cast<int>(it - axes.begin()), e[1].get<double>(),
                                                                    e[2].get<double>()};
    }
  }
  r.initial_m = n.number("initial_m", r.initial_m, -1, 1);
  r.final_m = n.number("final_m", r.final_m, -1, 1);
  r.step_time_s = n.number("step_time_s", r.step_time_s, 0, 1e6);
  r.offset_m = n.number("offset_m", r.offset_m, -1, 1);
  r.amplitude_m = n.number("amplitude_m", r.amplitude_m, 0, 1);
  r.frequency_hz = n.number("frequency_hz", r.frequency_hz, 0, 1e5);
  r.start_s = n.number("start_s", r.start_s, 0, 1e6);
  r.step_m = n.number("step_m", r.step_m, -1, 1);
  r.rise_time_s = n.number("rise_time_s", r.rise_time_s, 1e-4, 1e3);
  r.step_interval_s = n.number("step_interval_s", r.step_interval_s, 1e-4, 1e4);
  r.steps = static_cast<int>(n.integer("steps", r.steps, 1, 100000));
  r.exposure_s = n.number("exposure_s", r.exposure_s, 1e-6, 1e4);
  const std::string window = n.text("exposure_window", "after_rise", {"after_rise", "before_next_step"});
  r.exposure_window = window == "before_next_step" ? ReferenceSettings::ExposureWindow::kBeforeNextStep
                                                   : ReferenceSettings::ExposureWindow::kAfterRise;
  if (r.exposure_window == ReferenceSettings::ExposureWindow::kBeforeNextStep && n.has("exposure_delay_s")) {
    n.fail("exposure_delay_s", "applies to exposure_window: after_rise only (before_next_step settles for what the plateau leaves; remove it or --set reference.exposure_delay_s=null)");
  }
  r.exposure_delay_s = n.number("exposure_delay_s", r.exposure_delay_s, 0, 1e4);
  if (r.kind == ReferenceSettings::Kind::kCubicSteps &&
      r.rise_time_s + r.exposure_delay_s + r.exposure_s > r.step_interval_s + 1e-12) {
    n.fail("step_interval_s", "must leave room for rise_time_s + exposure_delay_s + exposure_s");
  }
  n.finish();
  return r;
}

}  // namespace hilnet
