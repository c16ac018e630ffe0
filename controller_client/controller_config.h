// Controller settings from a controller file (deploy/controllers/*.yaml). Not real-time safe.
#pragma once

#include "common/config_node.h"
#include "controller_client/controller_core.h"

namespace hilnet {

// Reads a controller file's tree; `node.file()` names the file in messages.
void parse_controller_params(ConfigNode node, ControllerSettings& out);
// Reads the scenario's `reference:` section.
ReferenceSettings parse_reference(ConfigNode node);

}  // namespace hilnet
