#include "plant_server/stage_config.h"

namespace hilnet {

StageParams parse_stage_params(ConfigNode n) {
  StageParams p;
  p.mass_kg = n.number("mass_kg", p.mass_kg, 1e-3, 1e4);
  p.izz_kg_m2 = n.number("izz_kg_m2", p.izz_kg_m2, 1e-6, 1e3);
  p.ixx_kg_m2 = n.number("ixx_kg_m2", p.ixx_kg_m2, 1e-6, 1e3);
  p.iyy_kg_m2 = n.number("iyy_kg_m2", p.iyy_kg_m2, 1e-6, 1e3);
  p.kz_n_per_m = n.number("kz_n_per_m", p.kz_n_per_m, 0, 1e10);
  p.ktheta_n_m_per_rad = n.number("ktheta_n_m_per_rad", p.ktheta_n_m_per_rad, 0, 1e8);
  p.kpsi_n_m_per_rad = n.number("kpsi_n_m_per_rad", p.kpsi_n_m_per_rad, 0, 1e8);
  p.cz_n_s_per_m = n.number("cz_n_s_per_m", p.cz_n_s_per_m, 0, 1e6);
  p.ctheta_n_m_s_per_rad = n.number("ctheta_n_m_s_per_rad", p.ctheta_n_m_s_per_rad, 0, 1e4);
  p.cpsi_n_m_s_per_rad = n.number("cpsi_n_m_s_per_rad", p.cpsi_n_m_s_per_rad, 0, 1e4);
  p.force_constant_n_per_a = n.number("force_constant_n_per_a", p.force_constant_n_per_a, 1e-3, 1e4);
  p.pitch_m = n.number("pitch_m", p.pitch_m, 1e-4, 1);
  p.nominal_gap_m = n.number("nominal_gap_m", p.nominal_gap_m, 1e-5, 0.1);
  p.motor3_x_force_torque = n.boolean("motor3_x_force_torque", p.motor3_x_force_torque);
  p.current_limit_a = n.number("current_limit_a", p.current_limit_a, 1e-3, 1e3);
  p.ifm_quantum_m = n.number("ifm_quantum_m", p.ifm_quantum_m, 1e-13, 1e-3);
  p.ifm_velocity_quantum_m_per_s = n.number("ifm_velocity_quantum_m_per_s", p.ifm_velocity_quantum_m_per_s, 1e-12, 1);
  p.distance_quantum_m = n.number("distance_quantum_m", p.distance_quantum_m, 1e-13, 1e-3);
  p.acoustic_force_std_n = n.number("acoustic_force_std_n", p.acoustic_force_std_n, 0, 1e3);
  p.acoustic_torque_std_n_m = n.number("acoustic_torque_std_n_m", p.acoustic_torque_std_n_m, 0, 1e2);
  p.acoustic_interval_s = n.number("acoustic_interval_s", p.acoustic_interval_s, 1e-6, 10);
  p.cable_stiffness_n_per_m = n.number("cable_stiffness_n_per_m", p.cable_stiffness_n_per_m, 0, 1e6);
  p.cable_preload_x_n = n.number("cable_preload_x_n", p.cable_preload_x_n, -1e3, 1e3);
  p.cable_preload_y_n = n.number("cable_preload_y_n", p.cable_preload_y_n, -1e3, 1e3);
  p.noise_seed = static_cast<uint64_t>(n.integer("noise_seed", static_cast<long long>(p.noise_seed), 0, 1ll << 62));
  p.substeps = static_cast<int>(n.integer("substeps", p.substeps, 1, 1000));
  n.finish();
  return p;
}

}  // namespace hilnet
