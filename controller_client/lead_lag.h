// The discrete lead-lag of Salvatore (1998) Fig. 3-5:
//
//   C(z) = K (z - lag_zero)/(z - 1) * (z - lead_zero)/(z - lead_pole)
//
// with the lead in the feedback path, normalised to unit DC gain so the loop
// has no steady-state error, and the lag split into a proportional and an
// integral part; the integral is clamped to the D/A range (anti-windup), and so
// is the output. Units are the converters' volts, as on the DSP: measurement in
// A/D volts, output in D/A volts.
#pragma once

#include "controller_client/siso_controller.h"

namespace hilnet {

struct LeadLagParams {
  double gain = 25.0;            // K, volts per volt
  double lag_zero = 0.9601;      // (3.12)
  double lead_zero = 0.965508;
  double lead_pole = 0.481909;
  double output_limit = 10.0;    // anti-windup and output clamp, in output units (D/A volts: its range)
};

class LeadLag final : public SisoController {
 public:
  // Not real-time safe: throws std::invalid_argument naming a bad parameter.
  explicit LeadLag(const LeadLagParams& p);

  void reset() noexcept override;
  void initialize_bumpless(double reference, double measurement, double output) noexcept override;
  void shift_output(double delta) noexcept override;
  bool continue_from(const SisoController& previous) noexcept override;
  double step(double reference, double measurement) noexcept override;

  double lead_gain() const noexcept { return lead_gain_; }
  double lag_gain() const noexcept { return lag_gain_; }
  double integral() const noexcept { return integral_; }

 private:
  LeadLagParams p_;
  double lead_gain_;    // (1 - pole) / (1 - zero): unit DC gain
  double lag_gain_;     // K / lead_gain_
  double integral_gain_;
  double lead_out_ = 0.0, lead_in_ = 0.0;  // lead state: previous output and input
  double integral_ = 0.0;
  double error_prev_ = 0.0;
};

}  // namespace hilnet
