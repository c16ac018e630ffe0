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
// `params:`; the module is imported here, so a syntax error is a one-line
// ConfigError naming its file and line before anything starts.
void parse_python(ConfigNode& n, ControllerSettings& s);
// An instance of the class for this plant: Class(params, plant), where params
// is the params mapping as a dict and plant describes the channels.
std::unique_ptr<UserLaw> make_python_law(const ControllerSettings& s, const UserLawContext& context);

}  // namespace hilnet
