#include "analysis/bearing_loop_model.h"

#include "plant_server/linearize.h"

#include <cmath>

namespace hilnet {

BearingLoopModel::Complex BearingLoopModel::filter(double w) const {
  if (filter_pole_rad_s <= 0.0) return filter_gain;
  return filter_gain / Complex(1.0, w / filter_pole_rad_s);
}

BearingLoopModel::Complex BearingLoopModel::continuous_plant(double w) const {
  const Eigen::Index n = plant.A.rows();
  const Eigen::MatrixXcd sI_A = Complex(0.0, w) * Eigen::MatrixXcd::Identity(n, n) - plant.A.cast<Complex>();
  const Eigen::VectorXcd x = sI_A.partialPivLu().solve(plant.B.cast<Complex>());
  return (plant.C.cast<Complex>() * x)(0) + plant.D(0, 0);
}

BearingLoopModel::Complex BearingLoopModel::discrete_plant(double w) const {
  return design::zoh_delayed_response(plant, sample_period_s, delay_s, w);
}

BearingLoopModel::Complex BearingLoopModel::controller_response(double w) const {
  if (!controller) throw ConfigError("the loop model has no linear controller (only lead_lag has one)");
  return design::evaluate(*controller, std::exp(Complex(0.0, w * sample_period_s)));
}

double configured_delay_s(const Scenario& s) {
  const double computation_s = s.mode == RunMode::kRealtime ? 0.0 : s.lockstep.latency_s;
  return computation_s + s.link.measurement.mean_delay_s() + s.link.command.mean_delay_s();
}

BearingLoopModel bearing_loop_model(const Scenario& s, double delay_s) {
  if (s.plant != PlantType::kBearing) throw ConfigError(s.file + ": plant: the loop model is the bearing's (this is " + s.plant_name + ")");
  BearingLoopModel m;
  m.sample_period_s = 1.0 / s.sample_rate_hz;
  m.delay_s = delay_s;
  m.junction_gain = s.bearing.junction.enabled ? s.bearing.junction.input_gain : 1.0;
  m.filter_gain = s.bearing.rc_filter.gain;
  m.filter_pole_rad_s = s.bearing.rc_filter.has_dynamics() ? s.bearing.rc_filter.pole_rad_s() : 0.0;

  // Linearise the plant without filter or junction: its output is then the
  // probe's reading in metres (V_i / probe gain).
  BearingParams p = s.bearing;
  p.junction.enabled = false;
  p.rc_filter.bandwidth_hz = 0.0;
  const BearingPlant bare(p);
  const LinearModel lin = linearize_at_operating_point(bare);
  // Differential drive (3.2): i1 = I - g u, i2 = I + g u for D/A volts u.
  const double g = p.amplifier.gain_a_per_v;
  Eigen::Vector2d drive(-g, g);
  m.plant.A = lin.A;
  m.plant.B = lin.B * drive;
  m.plant.C = lin.C.row(0) * p.probe.gain_v_per_m;
  m.plant.D = lin.D.row(0) * drive * p.probe.gain_v_per_m;

  if (s.controller().type == "lead_lag") {
    const LeadLagParams& c = s.controller().bearing.lead_lag;
    // K (z - lag_zero)/(z - 1) * (z - zero)/(z - pole), as printed in (3.12):
    // the implementation normalises the lead to unit DC gain and puts the
    // factor back into the lag (LeadLag), which leaves the product unchanged.
    design::TransferFunction tf;
    tf.num = design::poly({c.lag_zero, c.lead_zero});
    for (double& v : tf.num) v *= c.gain;
    tf.den = design::poly({1.0, c.lead_pole});
    tf.Ts = m.sample_period_s;
    m.controller = tf;
  }
  return m;
}

}  // namespace hilnet
