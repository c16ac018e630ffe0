// The wafer stepper's linear model as a control designer enters it: thesis
// (7.14)-(7.16), with the kinematic rows q1' = q2, q3' = q4, q5' = q6, q7' = q8
// and y1 = -q5 as the text of §7.3 and T0 (7.27) require (the printed (7.16)
// shows +q5). Inputs: F1, F2 and the floor acceleration x0''. Not real-time safe.
#pragma once

#include "controller_client/c2d.h"

namespace hilnet::design {

struct StepperMechanics {
  double m1_kg = 500, m2_kg = 50, m3_kg = 10, m4_kg = 5;
  double k1_n_per_m = 9000, k3_n_per_m = 1500, k4_n_per_m = 5e6;
  double b1_n_s_per_m = 800, b3_n_s_per_m = 15, b4_n_s_per_m = 700;
};

// A (8x8), B (8x3: F1, F2, x0''), C (2x8: y1, y2), D = 0, continuous.
StateSpace stepper_state_space(const StepperMechanics& m);

}  // namespace hilnet::design
