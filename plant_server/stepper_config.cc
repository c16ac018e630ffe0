#include "plant_server/stepper_config.h"

namespace hilnet {

namespace {
void parse_sensor(ConfigNode n, StepperSensor& s) {
  s.quantum_m = n.number("quantum_m", s.quantum_m, 1e-15, 1e-3);
  s.bits = static_cast<int>(n.integer("bits", s.bits, 2, 31));
  s.noise_std_m = n.number("noise_std_m", s.noise_std_m, 0, 1e-3);
  n.finish();
}
}  // namespace

StepperParams parse_stepper_params(ConfigNode n) {
  StepperParams p;
  p.m1_kg = n.number("m1_kg", p.m1_kg, 1e-3, 1e6);
  p.m2_kg = n.number("m2_kg", p.m2_kg, 1e-3, 1e6);
  p.m3_kg = n.number("m3_kg", p.m3_kg, 1e-3, 1e6);
  p.m4_kg = n.number("m4_kg", p.m4_kg, 1e-3, 1e6);
  p.k1_n_per_m = n.number("k1_n_per_m", p.k1_n_per_m, 0, 1e12);
  p.k3_n_per_m = n.number("k3_n_per_m", p.k3_n_per_m, 0, 1e12);
  p.k4_n_per_m = n.number("k4_n_per_m", p.k4_n_per_m, 0, 1e12);
  p.b1_n_s_per_m = n.number("b1_n_s_per_m", p.b1_n_s_per_m, 0, 1e9);
  p.b3_n_s_per_m = n.number("b3_n_s_per_m", p.b3_n_s_per_m, 0, 1e9);
  p.b4_n_s_per_m = n.number("b4_n_s_per_m", p.b4_n_s_per_m, 0, 1e9);
  if (n.has("friction_n")) n.fail("friction_n", "renamed: stepper.friction.coulomb_n (stepper.friction also takes model)");
  ConfigNode friction = n.child("friction");
  const std::string model = friction.text("model", "stick", {"stick", "sign", "viscous_sign"});
  p.friction.model = model == "sign"           ? StepperFriction::Model::kSign
                     : model == "viscous_sign" ? StepperFriction::Model::kViscousSign
                                               : StepperFriction::Model::kStick;
  p.friction.coulomb_n = friction.number("coulomb_n", p.friction.coulomb_n, 0, 1e5);
  // Up to 1e4 N s/m: 1000 N at the moves' 0.12 m/s peak, far past any bearing,
  // and a decay (220 1/s) that RK4 follows at any step up to 10 ms.
  p.friction.viscous_n_s_per_m = friction.number("viscous_n_s_per_m", p.friction.viscous_n_s_per_m, 0, 1e4);
  if (p.friction.model == StepperFriction::Model::kViscousSign && p.friction.viscous_n_s_per_m <= 0) {
    friction.fail("viscous_n_s_per_m", "model viscous_sign needs a viscous coefficient > 0");
  }
  if (p.friction.model != StepperFriction::Model::kViscousSign && p.friction.viscous_n_s_per_m > 0) {
    friction.fail("viscous_n_s_per_m", "applies to model viscous_sign only");
  }
  friction.finish();
  p.f1_limit_n = n.number("f1_limit_n", p.f1_limit_n, 1e-6, 1e6);
  p.f2_limit_n = n.number("f2_limit_n", p.f2_limit_n, 1e-6, 1e6);
  p.y1_limit_m = n.number("y1_limit_m", p.y1_limit_m, 1e-9, 1);
  ConfigNode floor = n.child("floor_vibration");
  p.floor.enabled = floor.boolean("enabled", p.floor.enabled);
  p.floor.e1_m_per_s2 = floor.number("e1_m_per_s2", p.floor.e1_m_per_s2, 0, 100);
  p.floor.w1_rad_s = floor.number("w1_rad_s", p.floor.w1_rad_s, 0, 1e5);
  p.floor.e2_m_per_s2 = floor.number("e2_m_per_s2", p.floor.e2_m_per_s2, 0, 100);
  p.floor.w2_rad_s = floor.number("w2_rad_s", p.floor.w2_rad_s, 0, 1e5);
  floor.finish();
  parse_sensor(n.child("lvdt"), p.lvdt);
  parse_sensor(n.child("interferometer"), p.interferometer);
  p.noise_seed = static_cast<uint64_t>(n.integer("noise_seed", static_cast<long long>(p.noise_seed), 0, 1ll << 62));
  p.substeps = static_cast<int>(n.integer("substeps", p.substeps, 1, 1000));
  n.finish();
  return p;
}

}  // namespace hilnet
