// Stepper parameters from a configuration section. Not real-time safe.
#pragma once

#include "common/config_node.h"
#include "plant_server/stepper_plant.h"

namespace hilnet {

// Reads the `stepper:` section; every key is optional (the thesis's values are
// the defaults) and checked for type and physical range.
StepperParams parse_stepper_params(ConfigNode node);

}  // namespace hilnet
