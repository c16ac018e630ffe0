// Control laws from shared libraries built outside hilnet (type: plugin).
// Not real-time safe.
#pragma once

#include "common/config_node.h"
#include "controller_client/controller_core.h"
#include "controller_client/user_law.h"

#include <memory>

namespace hilnet {

// Reads `library:` (relative to the controller file) and `params:`, loads the
// library and checks its ABI version; ConfigError naming the file otherwise.
void parse_plugin(ConfigNode& n, ControllerSettings& s);
// The plugin's law for this plant; its constructor reads and checks params.
std::unique_ptr<UserLaw> make_plugin_law(const ControllerSettings& s, const UserLawContext& context);

}  // namespace hilnet
