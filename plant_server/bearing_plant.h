// The 1-DOF magnetic bearing of Salvatore (1998), ch. 2: a target between two
// opposing E-core electromagnets, held by flexures, with its converters.
#pragma once

#include "plant_server/plant_model.h"
#include "plant_server/stepped_sine.h"
#include "sensors/analog.h"
#include "sensors/capacitance_probe.h"
#include "sensors/quantizer.h"

namespace hilnet {

// First structural resonance seen by the probe (thesis §2.5, §5.4.1): the sensed
// position is x + q, with q'' + 2 zeta w q' + w^2 q = participation * F / m. In the
// loop transmission it shows as complex zeros just below complex poles.
struct StructuralMode {
  bool enabled = false;
  double frequency_hz = 270.0;
  double damping_ratio = 0.02;
  double participation = 0.05;
};

// The thesis's loop-transmission setup (Fig. 3-6, (3.10)): a resistive summing
// junction between the probe electronics and the RC filter,
// V_o = input_gain V_i + source_gain V_s, with V_s a stepped sine.
struct SummingJunction {
  bool enabled = false;
  double input_gain = 1.0 / 11.0;    // R1 / (R1 + R2)
  double source_gain = 10.0 / 11.0;  // R2 / (R1 + R2)
  SteppedSine source;
};

struct BearingParams {
  double mass_kg = 1.15;                         // §2.5
  double added_mass_kg = 0.0;                    // weights added to the target (thesis §3.3, §5.4)
  bool flexure_enabled = true;
  double flexure_stiffness_n_per_m = 2218.0;     // §2.3, measured
  double damping_n_s_per_m = 0.0;                // the thesis neglects it
  double actuator1_constant_n_m2_per_a2 = 2.6e-6;   // §2.8
  double actuator2_constant_n_m2_per_a2 = 2.79e-6;  // §2.8
  double permeability_offset_m = 20e-6;          // g0, §2.8
  double nominal_gap_m = 260e-6;                 // x10 = x20: gap + g0 = 280 um (SPEC.md §1)
  double bias_current_a = 0.2;                   // I1 = I2, SPEC.md §1
  double disturbance_force_n = 0.0;              // d in (2.26)
  double initial_position_m = 0.0;
  StructuralMode mode;
  // Actuator chain: 12-bit +-10 V D/A -> 0.127 A/V current amplifier -> coils.
  int dac_bits = 12;
  double dac_range_v = 10.0;
  sensors::CurrentAmplifier amplifier{0.127, 1.27, 12000.0};
  // Sensor chain: probe -> RC divide-by-two 670 Hz filter -> 16-bit +-5 V A/D.
  sensors::CapacitanceProbe probe{3.937e4, 305e-6, 280e-6};
  sensors::FirstOrderLag rc_filter{0.5, 670.0};
  SummingJunction junction;                      // off: the probe drives the filter directly
  int adc_bits = 16;
  double adc_range_v = 5.0;
  // How a sample period is integrated. kExactCurrent takes the 12 kHz
  // amplifier (13 us, what forced 20 RK4 substeps) and the force transient it
  // causes in closed form, leaving RK4 the slow states; kRk4 integrates every
  // state, the reference it is checked against (at T/200).
  enum class Integrator { kExactCurrent, kRk4 };
  Integrator integrator = Integrator::kExactCurrent;
  int substeps = 4;
};

class BearingPlant final : public PlantModel {
 public:
  enum State : std::size_t { kPosition, kVelocity, kModeDisp, kModeVel, kCoil1, kCoil2, kFilter, kStates };

  // Not real-time safe: throws std::invalid_argument for inconsistent parameters.
  explicit BearingPlant(const BearingParams& p);

  std::string kind() const override { return "bearing"; }
  std::string constraint_message() const override { return "target touched a pole face"; }
  std::vector<std::string> state_names() const override;
  PlantDescriptor descriptor(const std::string& instance, double sample_rate_hz) const override;
  std::size_t state_size() const override { return kStates; }
  std::size_t command_size() const override { return 2; }
  std::size_t measurement_size() const override { return 1; }
  std::vector<std::string> truth_names() const override;

  void initial_state(StateVector& x) const noexcept override;
  void derivatives(double t, const StateVector& x, const ChannelValues& held,
                   StateVector& xdot) const noexcept override;
  void integrate(double t, double h, const ChannelValues& held, StateVector& x) const noexcept override;
  bool constrain(StateVector& x) const noexcept override;
  void sense(double t_s, const StateVector& x, std::array<int32_t, kMaxChannels>& counts) const noexcept override;
  ActuationResult actuate(const ChannelValues& command, ChannelValues& held,
                          ChannelValues& applied) const noexcept override;
  void safe_actuation(ChannelValues& held, ChannelValues& applied) const noexcept override;
  void truth(double t_s, const StateVector& x, double* out) const noexcept override;
  void hold_exact(const ChannelValues& command, ChannelValues& held) const noexcept override;
  void sensed_si(const StateVector& x, double* y) const noexcept override;
  int substeps() const noexcept override { return p_.substeps; }
  std::vector<bool> active_states() const override;

  // Real-time safe helpers, public for tests and linearisation.
  double net_force_n(double position_m, double i1_a, double i2_a) const noexcept;
  double sensed_position_m(const StateVector& x) const noexcept;
  double adc_input_v(double t_s, const StateVector& x) const noexcept;
  // The voltage into the RC filter: the probe's, or the junction's output V_o.
  double filter_input_v(double t_s, const StateVector& x) const noexcept;
  double current_limit_a() const noexcept;
  const BearingParams& params() const noexcept { return p_; }

 private:
  // Force per squared ampere of each actuator at position x: towards +x (actuator 2)
  // and towards -x (actuator 1), in N/A^2.
  struct ActuatorGains {
    double pull_plus;
    double pull_minus;
  };
  ActuatorGains actuator_gains(double x) const noexcept;
  double coil_current(const StateVector& x, const ChannelValues& held, int coil) const noexcept;

  BearingParams p_;
  sensors::Dac dac_;
  sensors::Adc adc_;
};

}  // namespace hilnet
