// Fixed-step classical Runge-Kutta over a PlantModel. Real-time safe.
#pragma once

#include "plant_server/plant_model.h"

#include <type_traits>

namespace hilnet {

// One RK4 step of length h from (t, x) with the actuators held at `held`.
// Called with a final model class, the derivatives and the state size are
// known at compile time (no virtual calls, loops of the model's own length).
// A final (built-in) model writes every derivative, so its stage vectors are
// left uninitialised: clearing 5 x 32 doubles cost more than the step. A
// plugin's derivatives() may leave some unwritten; they stay zero for it.
template <typename Model>
inline void rk4_step(const Model& model, double t, double h, const ChannelValues& held, StateVector& x) noexcept {
  const std::size_t n = model.state_size();
  StateVector k1, k2, k3, k4, tmp;
  if constexpr (!std::is_final_v<Model>) {
    k1.fill(0.0), k2.fill(0.0), k3.fill(0.0), k4.fill(0.0), tmp.fill(0.0);
  }
  model.derivatives(t, x, held, k1);
  for (std::size_t i = 0; i < n; ++i) tmp[i] = x[i] + 0.5 * h * k1[i];
  model.derivatives(t + 0.5 * h, tmp, held, k2);
  for (std::size_t i = 0; i < n; ++i) tmp[i] = x[i] + 0.5 * h * k2[i];
  model.derivatives(t + 0.5 * h, tmp, held, k3);
  for (std::size_t i = 0; i < n; ++i) tmp[i] = x[i] + h * k3[i];
  model.derivatives(t + h, tmp, held, k4);
  for (std::size_t i = 0; i < n; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

}  // namespace hilnet
