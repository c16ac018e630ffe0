// The 1-DOF wafer stepper of Salvatore (1998), ch. 7 (Fig. 7-1): machine base on
// isolation legs, coarse stage on plain bearings with Coulomb friction, fine
// stage on flexures, mirror on a kinematic coupling. States are the relative
// displacements and velocities q1..q8 of (7.14); inputs the forces F1, F2; the
// floor acceleration (7.1) drives the base. Sensors: an LVDT for y1 (25 nm) and
// an interferometer for y2 (2.5 nm).
#pragma once

#include "plant_server/plant_model.h"
#include "sensors/quantizer.h"

#include <cstdint>

namespace hilnet {

struct FloorVibration {
  bool enabled = true;
  double e1_m_per_s2 = 3e-7;  // (7.1)
  double w1_rad_s = 1.0;
  double e2_m_per_s2 = 1e-4;
  double w2_rad_s = 20.0;
};

struct StepperSensor {
  double quantum_m;
  int bits;               // range = quantum * 2^(bits-1); beyond it the reading saturates
  double noise_std_m = 0.0;
};

// The coarse stage's friction on the base (thesis §7.3: 10 sgn(q4)). How a
// simulation treats sgn at zero velocity decides whether the stage can rest:
//   stick        exact Coulomb friction: the stage rests while the net force
//                stays within coulomb_n (reversals and breakaways located
//                inside the integration step);
//   sign         -coulomb_n sgn(q4), evaluated once per fixed integration step
//                and held over it (an explicit fixed-step simulation that
//                computes the friction once per step, e.g. ode1 or a friction
//                block at the sample time): at rest it flips from step to
//                step (the chattering of the thesis's Fig. 8-18), so the stage
//                never sticks;
//   viscous_sign Simulink's Coulomb and Viscous Friction block,
//                -(coulomb_n sgn(q4) + viscous_n_s_per_m q4): the sign as in
//                sign, the viscous part (smooth) at every integrator stage.
struct StepperFriction {
  enum class Model { kStick, kSign, kViscousSign };
  Model model = Model::kStick;
  double coulomb_n = 10.0;
  double viscous_n_s_per_m = 0.0;  // viscous_sign only
};

struct StepperParams {
  double m1_kg = 500, m2_kg = 50, m3_kg = 10, m4_kg = 5;         // thesis table, §7.3
  double k1_n_per_m = 9000, k3_n_per_m = 1500, k4_n_per_m = 5e6;
  double b1_n_s_per_m = 800, b3_n_s_per_m = 15, b4_n_s_per_m = 700;
  StepperFriction friction;
  double f1_limit_n = 200.0, f2_limit_n = 50.0;
  double y1_limit_m = 200e-6;         // |y1| must stay below this (flexure travel)
  FloorVibration floor;
  StepperSensor lvdt{25e-9, 14};      // about a 14-bit converter (§7.1): +-204.8 um
  StepperSensor interferometer{2.5e-9, 26};  // +-84 mm
  uint64_t noise_seed = 1;
  int substeps = 10;
};

class StepperPlant final : public PlantModel {
 public:
  enum State : std::size_t { kQ1, kQ2, kQ3, kQ4, kQ5, kQ6, kQ7, kQ8, kStates };

  // Not real-time safe: throws std::invalid_argument for inconsistent parameters.
  explicit StepperPlant(const StepperParams& p);

  std::string kind() const override { return "stepper"; }
  std::string constraint_message() const override { return "fine stage beyond the |y1| limit"; }
  std::vector<std::string> state_names() const override;
  PlantDescriptor descriptor(const std::string& instance, double sample_rate_hz) const override;
  std::size_t state_size() const override { return kStates; }
  std::size_t command_size() const override { return 2; }
  std::size_t measurement_size() const override { return 2; }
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

  // Real-time safe helpers, public for tests.
  double floor_acceleration_m_per_s2(double t) const noexcept;
  // The friction force on the coarse stage that keeps it stuck (q4' = 0) now.
  double holding_friction_n(const StateVector& x, const ChannelValues& held) const noexcept;
  const StepperParams& params() const noexcept { return p_; }

 private:
  // Friction regime over an integration interval: stuck, sliding one way, or
  // (the sign models) a force fixed for the step.
  enum class Regime { kStuck, kSlidingPositive, kSlidingNegative, kFixedForce };
  // The sign models' Coulomb force for a step that starts at x.
  double sampled_coulomb_n(const StateVector& x) const noexcept;
  Regime regime(const StateVector& x, const ChannelValues& held) const noexcept;
  // fixed_friction_n: the Coulomb force under Regime::kFixedForce.
  void derivatives_in(Regime r, double fixed_friction_n, double t, const StateVector& x, const ChannelValues& held,
                      StateVector& xdot) const noexcept;
  void rk4_in(Regime r, double fixed_friction_n, double t, double h, const ChannelValues& held,
              StateVector& x) const noexcept;
  // True when the regime stops holding at the end of the interval.
  bool regime_ends(Regime r, const StateVector& x, const ChannelValues& held) const noexcept;
  double noise(double t_s, int channel, double std_m) const noexcept;

  StepperParams p_;
  double viscous_friction_n_s_per_m_;  // viscous_sign's coefficient, else 0
  sensors::BipolarQuantizer lvdt_, interferometer_;
};

}  // namespace hilnet
