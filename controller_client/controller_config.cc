#include "controller_client/controller_config.h"

#include <stdexcept>

namespace hilnet {

namespace {

void parse_sliding(ConfigNode& n, ControllerSettings& s) {
  SlidingParams& p = s.sliding;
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

}  // namespace

void parse_controller_params(ConfigNode n, ControllerSettings& s) {
  s.type = n.required_text("type", {"lead_lag", "feedback_linearization", "sliding"});
  s.name = n.required_text("name");
  s.file = n.file();
  n.text("source", "");
  s.sample_rate_hz = n.required_number("sample_rate_hz", 1, 1e6);
  if (s.type == "sliding") {
    parse_sliding(n, s);
    return;
  }
  LeadLagParams& p = s.lead_lag;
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
    BearingModel& m = s.model;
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

ReferenceSettings parse_reference(ConfigNode n) {
  ReferenceSettings r;
  const std::string type = n.text("type", "step", {"step", "sine"});
  r.kind = type == "step" ? ReferenceSettings::Kind::kStep : ReferenceSettings::Kind::kSine;
  r.initial_m = n.number("initial_m", r.initial_m, -1, 1);
  r.final_m = n.number("final_m", r.final_m, -1, 1);
  r.step_time_s = n.number("step_time_s", r.step_time_s, 0, 1e6);
  r.offset_m = n.number("offset_m", r.offset_m, -1, 1);
  r.amplitude_m = n.number("amplitude_m", r.amplitude_m, 0, 1);
  r.frequency_hz = n.number("frequency_hz", r.frequency_hz, 0, 1e5);
  r.start_s = n.number("start_s", r.start_s, 0, 1e6);
  n.finish();
  return r;
}

}  // namespace hilnet
