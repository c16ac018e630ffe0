// Maglev stage parameters from a configuration section. Not real-time safe.
#pragma once

#include "common/config_node.h"
#include "plant_server/stage_plant.h"

namespace hilnet {

// Reads the `stage:` section; every key is optional (the paper's values and
// the documented disturbance defaults) and checked for type and range.
StageParams parse_stage_params(ConfigNode node);

}  // namespace hilnet
