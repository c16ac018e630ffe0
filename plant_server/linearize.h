// Numerical linearisation of an emulated plant at an operating point. Not real-time safe.
#pragma once

#include "plant_server/plant_model.h"

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace hilnet {

struct LinearModel {
  Eigen::MatrixXd A, B, C, D;   // continuous time
  std::vector<std::string> states, inputs, outputs;
};

// x' = A dx + B du, y = C dx + D du about (x0, command0): inputs are the actuator
// commands in SI, outputs the measured quantities in SI before quantisation.
// Central differences with steps scaled to each variable. Only the model's
// active states are kept (a disabled structural mode contributes none).
LinearModel linearize(const PlantModel& model, const StateVector& x0, const ChannelValues& command0);

// The model's own operating point: initial state, commands at their operating values.
LinearModel linearize_at_operating_point(const PlantModel& model);

}  // namespace hilnet
