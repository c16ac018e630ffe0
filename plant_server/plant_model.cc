#include "plant_server/plant_model.h"

#include "plant_server/integrator.h"

namespace hilnet {

void PlantModel::integrate(double t, double h, const ChannelValues& held, StateVector& x) const noexcept {
  rk4_step(*this, t, h, held, x);
}

}  // namespace hilnet
