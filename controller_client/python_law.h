// Control laws written in Python (type: python): an embedded CPython calls
// the user's class once per sample with numpy arrays in SI units. Not
// real-time safe; see docs/extending.md for the class's methods.
#pragma once

#include "common/config_node.h"
#include "controller_client/controller_core.h"
#include "controller_client/user_law.h"

#include <memory>

namespace hilnet {

// Reads `module:` (a .py file, relative to the controller file), `class:` and
// `params:`. Imports nothing: only the controller process (and hilnet check)
// runs user code.
void parse_python(ConfigNode& n, ControllerSettings& s);
// Imports the module (once per process) and makes an instance of the class
// for this plant: Class(params, plant), params the params mapping as a dict,
// plant the channels. A syntax error or an exception in the constructor is a
// one-line ConfigError naming the file and line.
std::unique_ptr<UserLaw> make_python_law(const ControllerSettings& s, const UserLawContext& context);

}  // namespace hilnet
