// Feedback linearisation of the magnetic bearing, Salvatore (1998) ch. 4.
//
// Driving one coil at a time, (4.9) turns the bearing into a double integrator
// x'' = v: for v >= 0, i1 = 0, i2 = (g0 + x0 - x) sqrt(M v / C2); for v < 0,
// i1 = (g0 + x0 + x) sqrt(-M v / C1), i2 = 0. It uses the controller's model of
// the plant, which the emulated plant need not match (added mass, actuator
// constants): that mismatch is what the thesis's robustness experiments probe.
#pragma once

namespace hilnet {

struct BearingModel {
  double mass_kg = 1.15;
  double actuator1_constant_n_m2_per_a2 = 2.6e-6;
  double actuator2_constant_n_m2_per_a2 = 2.79e-6;
  double permeability_offset_m = 20e-6;
  double nominal_gap_m = 260e-6;
};

class FeedbackLinearization {
 public:
  // Not real-time safe: throws std::invalid_argument for a non-positive parameter.
  explicit FeedbackLinearization(const BearingModel& model);
  // Real-time safe: coil currents giving acceleration v_m_per_s2 at position x_m.
  void currents(double v_m_per_s2, double x_m, double& i1_a, double& i2_a) const noexcept;
  // Real-time safe: the acceleration the model predicts for these currents (the inverse map).
  double acceleration(double x_m, double i1_a, double i2_a) const noexcept;

 private:
  BearingModel m_;
};

}  // namespace hilnet
