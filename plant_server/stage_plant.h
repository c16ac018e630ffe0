// The 6-DOF maglev stage of Hu & Kim (SPEC.md §3): a rigid platen levitated by
// three aerostatic bearings (vertical springs and dampers) and moved by three
// three-phase planar motors over a Halbach array. The plant takes the nine
// phase currents and applies the motors' force law (1): sinusoidal in each
// motor's in-plane position, exp(-gamma1 * gap) in its actual gap, so the
// DQ-linear model is only the controller's approximation. Sensors: three
// laser interferometers (position 0.6 nm and velocity) and three laser
// distance sensors (15 nm) at documented points of the platen.
#pragma once

#include "plant_server/plant_model.h"
#include "sensors/quantizer.h"

#include <array>
#include <cstdint>

namespace hilnet {

struct PlanarPoint {
  double x_m, y_m;  // in the platen frame, from the centre of mass
};

struct StageParams {
  double mass_kg = 5.91;
  double izz_kg_m2 = 0.054, ixx_kg_m2 = 0.033, iyy_kg_m2 = 0.025;
  double kz_n_per_m = 7.06e5, ktheta_n_m_per_rad = 1.115e4, kpsi_n_m_per_rad = 1.165e4;
  double cz_n_s_per_m = 0.0;  // the paper gives none
  double ctheta_n_m_s_per_rad = 2.0, cpsi_n_m_s_per_rad = 2.0;
  // Force law (1): amplitude K0 exp(-gamma1 (gap - z0)), K0 = 1/2 mu0 M0 eta0 Nm G exp(-gamma1 z0) = 20.15 N/A.
  double force_constant_n_per_a = 20.15;
  double pitch_m = 50.98e-3;  // l; gamma1 = 2 pi / l
  double nominal_gap_m = 2.32e-3;
  // Motor centres (SPEC.md §3 arms): I at (-l1x, -l1y), II at (+l2x, -l2y), III at (-l3x, +l3y).
  // The horizontal arms of (8), 49.745 and 52.719 mm, are the x of I and II.
  std::array<PlanarPoint, 3> motors{{{-49.745e-3, -44.8e-3}, {52.719e-3, -44.8e-3}, {-1.3e-3, 84.3e-3}}};
  bool motor3_x_force_torque = false;  // motor III's f_x is 84.3 mm off the centre line; the paper ignores it
  double current_limit_a = 3.0;        // each phase amplifier
  // Sensors: interferometer X on the line y = ifm_x_at_y_m; Y1, Y2 at x = -+ifm_y_half_span_m.
  double ifm_x_at_y_m = 0.0, ifm_y_half_span_m = 50e-3;
  double ifm_quantum_m = 0.6e-9;
  double ifm_velocity_quantum_m_per_s = 1e-6;  // the Doppler counter's velocity word
  std::array<PlanarPoint, 3> distance_sensors{{{-60e-3, -50e-3}, {60e-3, -50e-3}, {0.0, 70e-3}}};
  double distance_quantum_m = 15e-9;
  // Disturbances (defaults: see docs/results.md): the air bearings' acoustic
  // noise as a random force and torque, new every acoustic_interval_s; the
  // umbilical cable as a spring with a preload, in x and y.
  double acoustic_force_std_n = 0.002;
  double acoustic_torque_std_n_m = 1e-4;
  double acoustic_interval_s = 1e-3;
  double cable_stiffness_n_per_m = 50.0;
  double cable_preload_x_n = 0.05, cable_preload_y_n = -0.03;
  uint64_t noise_seed = 7;
  int substeps = 4;
};

class StagePlant final : public PlantModel {
 public:
  enum State : std::size_t { kX, kY, kPhi, kVx, kVy, kVphi, kZ, kTheta, kPsi, kVz, kVtheta, kVpsi, kStates };
  enum Channel : std::size_t { kIfmX, kIfmY1, kIfmY2, kIfmVx, kIfmVy1, kIfmVy2, kDist1, kDist2, kDist3, kChannels };

  // Not real-time safe: throws std::invalid_argument for inconsistent parameters.
  explicit StagePlant(const StageParams& p);

  std::string kind() const override { return "stage"; }
  std::string constraint_message() const override { return "stage constraint"; }
  std::vector<std::string> state_names() const override;
  PlantDescriptor descriptor(const std::string& instance, double sample_rate_hz) const override;
  std::size_t state_size() const override { return kStates; }
  std::size_t command_size() const override { return 9; }
  std::size_t measurement_size() const override { return kChannels; }
  std::vector<std::string> truth_names() const override;

  void initial_state(StateVector& x) const noexcept override;
  void derivatives(double t, const StateVector& x, const ChannelValues& held,
                   StateVector& xdot) const noexcept override;
  bool constrain(StateVector&) const noexcept override { return false; }
  void sense(double t_s, const StateVector& x, std::array<int32_t, kMaxChannels>& counts) const noexcept override;
  ActuationResult actuate(const ChannelValues& command, ChannelValues& held,
                          ChannelValues& applied) const noexcept override;
  void safe_actuation(ChannelValues& held, ChannelValues& applied) const noexcept override;
  void truth(double t_s, const StateVector& x, double* out) const noexcept override;
  void hold_exact(const ChannelValues& command, ChannelValues& held) const noexcept override;
  void sensed_si(const StateVector& x, double* y) const noexcept override;
  int substeps() const noexcept override { return p_.substeps; }

  // Real-time safe, public for tests: force law (1) of motor i (0..2) from its
  // phase currents at the platen state x: the in-plane force (y for I and II,
  // x for III) and the vertical force.
  void motor_force(std::size_t motor, const StateVector& x, const double* i_abc, double& f_plane_n,
                   double& f_z_n) const noexcept;
  const StageParams& params() const noexcept { return p_; }

 private:
  double disturbance(double t, int axis, double std) const noexcept;

  StageParams p_;
  double gamma1_;
};

}  // namespace hilnet
