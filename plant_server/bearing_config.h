// Bearing parameters from a configuration section. Not real-time safe.
#pragma once

#include "common/config_node.h"
#include "plant_server/bearing_plant.h"

namespace hilnet {

// Reads the `bearing:` section; every key is optional (the thesis's values are
// the defaults) and checked for type and physical range.
BearingParams parse_bearing_params(ConfigNode node);

}  // namespace hilnet
