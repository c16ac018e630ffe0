// A plant of the user's own: what a plant plugin (a shared library built
// outside hilnet, docs/extending.md) implements. It is a PlantModel like
// hilnet's own three: the state, its derivatives, the sensor chain (raw
// converter counts) and the actuator chain (clamping, D/A), and the
// descriptor that tells controllers the counts' scales and the limits.
//
// This header is installed (`./hilnet install`); a change to anything a
// plugin sees (here, plant_model.h, transport/domain_types.h) bumps
// HILNET_PLANT_PLUGIN_ABI_VERSION, and hilnet refuses a plugin built
// against another version.
#pragma once

#include "common/config_node.h"
#include "plant_server/plant_model.h"

#include <cstdint>

#define HILNET_PLANT_PLUGIN_ABI_VERSION 1u

// What a plant plugin exports (HILNET_PLANT_PLUGIN writes both).
extern "C" {
using hilnet_plant_plugin_abi_version_fn = uint32_t();
// A new model. `params` is the scenario's `plant: {params: ...}` mapping:
// read it with ConfigNode's getters (they range-check and name the file and
// key in their one-line errors) and call params.finish() to refuse unknown keys.
using hilnet_plant_plugin_create_fn = hilnet::PlantModel*(hilnet::ConfigNode params);
}

// In one source file of the plugin: HILNET_PLANT_PLUGIN(MyPlant), where
// MyPlant derives from hilnet::PlantModel and has MyPlant(ConfigNode).
#define HILNET_PLANT_PLUGIN(PlantClass)                                                                        \
  extern "C" __attribute__((visibility("default"))) uint32_t hilnet_plant_plugin_abi_version() {               \
    return HILNET_PLANT_PLUGIN_ABI_VERSION;                                                                    \
  }                                                                                                            \
  extern "C" __attribute__((visibility("default"))) hilnet::PlantModel* hilnet_plant_plugin_create(            \
      hilnet::ConfigNode params) {                                                                             \
    return new PlantClass(params);                                                                             \
  }
