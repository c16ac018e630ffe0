#include "controller_client/stepper_model.h"

namespace hilnet::design {

StateSpace stepper_state_space(const StepperMechanics& p) {
  const double m1 = p.m1_kg, m2 = p.m2_kg, m3 = p.m3_kg, m4 = p.m4_kg;
  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(8, 8);
  s.A(0, 1) = s.A(2, 3) = s.A(4, 5) = s.A(6, 7) = 1.0;
  s.A(1, 0) = -p.k1_n_per_m / m1;
  s.A(1, 1) = -p.b1_n_s_per_m / m1;
  s.A(3, 0) = p.k1_n_per_m / m1;
  s.A(3, 1) = p.b1_n_s_per_m / m1;
  s.A(3, 4) = p.k3_n_per_m / m2;
  s.A(3, 5) = p.b3_n_s_per_m / m2;
  s.A(5, 4) = -p.k3_n_per_m * (1 / m3 + 1 / m2);
  s.A(5, 5) = -p.b3_n_s_per_m * (1 / m3 + 1 / m2);
  s.A(5, 6) = p.k4_n_per_m / m3;
  s.A(5, 7) = p.b4_n_s_per_m / m3;
  s.A(7, 4) = p.k3_n_per_m / m3;
  s.A(7, 5) = p.b3_n_s_per_m / m3;
  s.A(7, 6) = -p.k4_n_per_m * (1 / m4 + 1 / m3);
  s.A(7, 7) = -p.b4_n_s_per_m * (1 / m4 + 1 / m3);
  s.B = Eigen::MatrixXd::Zero(8, 3);
  s.B(1, 0) = -1 / m1;
  s.B(1, 2) = -1;
  s.B(3, 0) = 1 / m2 + 1 / m1;
  s.B(3, 1) = -1 / m2;
  s.B(5, 0) = -1 / m2;
  s.B(5, 1) = 1 / m2 + 1 / m3;
  s.B(7, 1) = -1 / m3;
  s.C = Eigen::MatrixXd::Zero(2, 8);
  s.C(0, 4) = -1;
  s.C(1, 2) = s.C(1, 4) = s.C(1, 6) = -1;
  s.D = Eigen::MatrixXd::Zero(2, 3);
  return s;
}

}  // namespace hilnet::design
