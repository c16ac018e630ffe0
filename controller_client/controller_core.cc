#include "controller_client/controller_core.h"

#include "controller_client/law_registry.h"

#include <cmath>
#include <stdexcept>

namespace hilnet {

ControllerCore::ControllerCore(const ControllerSettings& s, const PlantDescriptor& plant) : controller_id_(s.controller_id) {
  require_fit(std::fabs(plant.sample_rate_hz - s.sample_rate_hz) < 1e-9 * s.sample_rate_hz,
              "'" + s.name + "' is designed for " + std::to_string(s.sample_rate_hz) + " Hz, plant samples at " +
                  std::to_string(plant.sample_rate_hz) + " Hz");
  law_ = law_kind(s.type).make(s, plant);
}

}  // namespace hilnet
