// Plants from shared libraries built outside hilnet (plant: {type: plugin}).
// Not real-time safe.
#pragma once

#include "common/user_code.h"
#include "plant_server/plant_model.h"

#include <memory>

namespace hilnet {

// Loads the library (once per process), checks its ABI version and makes the
// plugin's model; its constructor reads and checks the params. The model's
// kind() must be a name no built-in plant has (built-in controllers accept
// a plant by that name). ConfigError naming `file` otherwise.
std::unique_ptr<PlantModel> make_plugin_plant(const UserCodeSource& source, const std::string& file);

}  // namespace hilnet
