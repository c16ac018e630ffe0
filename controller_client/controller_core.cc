#include "controller_client/controller_core.h"

#include <cmath>
#include <stdexcept>

namespace hilnet {

ControllerCore::ControllerCore(const ControllerSettings& s, const PlantDescriptor& plant) : controller_id_(s.controller_id) {
  require_fit(std::fabs(plant.sample_rate_hz - s.sample_rate_hz) < 1e-9 * s.sample_rate_hz,
              "'" + s.name + "' is designed for " + std::to_string(s.sample_rate_hz) + " Hz, plant samples at " +
                  std::to_string(plant.sample_rate_hz) + " Hz");
  if (s.type == "mimo_lead_lag") {
    law_ = std::make_unique<MimoLeadLag>(s.mimo, s.reference, plant);
  } else if (s.type == "stage_lqr_lqg") {
    law_ = std::make_unique<StageControl>(s.stage, s.reference, plant);
  } else if (s.type == "lqg") {
    law_ = std::make_unique<LqgControl>(s.lqg, s.reference, plant);
  } else {
    BearingControlSettings b = s.bearing;
    b.type = s.type;
    law_ = std::make_unique<BearingControl>(b, s.reference, plant);
  }
}

}  // namespace hilnet
