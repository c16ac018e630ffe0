// Control laws from shared libraries built outside hilnet (type: plugin).
// Not real-time safe.
#pragma once

#include "common/config_node.h"
#include "controller_client/controller_core.h"
#include "controller_client/user_law.h"

#include <memory>

namespace hilnet {

// Reads `library:` (relative to the controller file) and `params:`. Loads
// nothing: only the controller process (and hilnet check) runs user code.
void parse_plugin(ConfigNode& n, ControllerSettings& s);
// Loads the library (once per process), checks its ABI version and makes the
// plugin's law for this plant; its constructor reads and checks params.
// ConfigError naming the file otherwise.
std::unique_ptr<UserLaw> make_plugin_law(const ControllerSettings& s, const UserLawContext& context);

}  // namespace hilnet
