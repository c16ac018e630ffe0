#include "plant_server/plugin_plant.h"

#include "plant_server/user_plant.h"

namespace hilnet {

namespace {

constexpr PluginSymbols kPlantPlugin{"plant", "HILNET_PLANT_PLUGIN", "hilnet_plant_plugin_abi_version",
                                     "hilnet_plant_plugin_create", HILNET_PLANT_PLUGIN_ABI_VERSION};

bool is_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

// "m", "A", "N", "rad", "m/s", "V"...
bool is_unit(const std::string& s) {
  if (s.empty() || s.size() > 16) return false;
  for (char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '/' || c == '^' || c == '*')) return false;
  }
  return true;
}

}  // namespace

std::unique_ptr<PlantModel> make_plugin_plant(const UserCodeSource& source, const std::string& file) {
  auto* create = reinterpret_cast<hilnet_plant_plugin_create_fn*>(load_plugin_factory(source, file, kPlantPlugin));
  const std::string where = file + ": " + source.path_key + ": " + source.path;
  std::unique_ptr<PlantModel> model;
  try {
    model.reset(create(ConfigNode(&source.params, file, source.params_path)));
  } catch (const std::exception&) {
    throw;
  } catch (...) {
    throw ConfigError(where + ": creating the plant threw something that is not a std::exception");
  }
  if (!model) throw ConfigError(where + " made no plant");
  const std::string kind = model->kind();
  if (!is_name(kind)) throw ConfigError(where + ": kind() '" + kind.substr(0, 64) + "' is not a name (a-z, 0-9, _; at most 64)");
  if (kind == "bearing" || kind == "stepper" || kind == "stage" || kind == "plugin") {
    throw ConfigError(where + ": kind() '" + kind + "' is a built-in plant's name; built-in controllers would take it for that plant");
  }
  if (model->state_size() > kMaxStates || model->command_size() > kMaxChannels || model->measurement_size() > kMaxChannels) {
    throw ConfigError(where + ": at most " + std::to_string(kMaxStates) + " states and " + std::to_string(kMaxChannels) +
                      " measurement and command channels");
  }
  const PlantDescriptor d = model->descriptor(kind, 1000.0);
  if (d.measurements.size() != model->measurement_size() || d.commands.size() != model->command_size()) {
    throw ConfigError(where + ": its descriptor's channels differ from measurement_size() and command_size()");
  }
  // Channel names and units become column names, file names and plot labels.
  for (const auto* channels : {&d.measurements, &d.commands}) {
    for (const ChannelDescriptor& c : *channels) {
      if (!is_name(c.name)) throw ConfigError(where + ": channel name '" + c.name.substr(0, 64) + "' is not a name (a-z, 0-9, _; at most 64)");
      if (!is_unit(c.unit)) throw ConfigError(where + ": channel " + c.name + ": unit '" + c.unit.substr(0, 16) + "' is not an SI unit symbol");
    }
  }
  for (const std::string& t : model->truth_names()) {
    if (!is_name(t)) throw ConfigError(where + ": truth name '" + t.substr(0, 64) + "' is not a name (a-z, 0-9, _; at most 64)");
  }
  return model;
}

}  // namespace hilnet
