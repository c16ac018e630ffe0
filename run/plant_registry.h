// The plant kinds a scenario can name (`plant:`), one line each in
// plant_registry.cc: the name, the reader of its parameters and the factory
// of its model. A model's descriptor, sensors and actuators are its own
// (plant_server/plant_model.h); the run report picks the plant's figures of
// merit and plots by its type, and gives a plugin plant the generic ones.
// Not real-time safe.
#pragma once

#include "run/scenario.h"

#include <memory>
#include <string>
#include <vector>

namespace hilnet {

struct PlantKind {
  PlantType type;
  const char* name;
  // Reads the plant's parameters (its block, `bearing:` and so on, or for a
  // plugin the `plant:` mapping) from the scenario's top level into s.
  void (*read)(ConfigNode& top, Scenario& s);
  std::unique_ptr<PlantModel> (*make)(const Scenario& s);
};

const PlantKind& plant_kind(PlantType type);
// The built-in plants' names (a plugin is named by a mapping, not a name).
std::vector<std::string> built_in_plant_names();
const PlantKind& built_in_plant_kind(const std::string& name);  // one of built_in_plant_names()

// A plugin plant's mapping in a scenario tree (library already absolute):
// loads the library, makes the model once and writes its kind() into the
// tree as plant.kind, which the reader needs and which loads nothing.
// Nothing for a built-in plant. ConfigError when the library cannot make a
// plant, or a kind given in the scenario is not the library's.
void record_plugin_plant_kind(nlohmann::json& tree, const std::string& file);

}  // namespace hilnet
