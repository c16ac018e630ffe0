#include "plant_server/plugin_plant.h"

#include "plant_server/sample_log.h"
#include "plant_server/user_plant.h"

#include <set>

namespace hilnet {

namespace {

constexpr PluginSymbols kPlantPlugin{"plant", "HILNET_PLANT_PLUGIN", "hilnet_plant_plugin_abi_version",
                                     "hilnet_plant_plugin_create", HILNET_PLANT_PLUGIN_ABI_VERSION};

// A channel's or truth's name: it becomes a column of samples.csv, a MATLAB
// variable, a plot's file name and label.
bool is_name(const std::string& s) {
  if (s.empty() || s.size() > 48 || !(s[0] >= 'a' && s[0] <= 'z')) return false;
  for (char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  // Not to be taken for one of the columns hilnet derives from a channel.
  return s.rfind("reference_", 0) != 0 && s.find("_applied_") == std::string::npos &&
         s.find("_commanded_") == std::string::npos;
}

// An SI unit written plainly, as it ends a column's name: "m", "A", "N",
// "rad", "m_per_s" (no "/", which would make the column's plot a path).
bool is_unit(const std::string& s) {
  if (s.empty() || s.size() > 16) return false;
  for (char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

void check_model(const PlantModel& model, const std::string& kind, const std::string& where) {
  const std::string name_rule = "is not a name (a-z, 0-9, _, from a letter; at most 48; not reference_..., ..._applied_..., ..._commanded_...)";
  if (model.state_size() > kMaxStates || model.command_size() > kMaxChannels || model.measurement_size() > kMaxChannels ||
      model.truth_names().size() > kMaxTruths) {
    throw ConfigError(where + ": at most " + std::to_string(kMaxStates) + " states, " + std::to_string(kMaxChannels) +
                      " measurement and command channels and " + std::to_string(kMaxTruths) + " truth names");
  }
  if (model.state_names().size() != model.state_size()) throw ConfigError(where + ": state_names() differs from state_size()");
  if (model.substeps() < 1) throw ConfigError(where + ": substeps() must be 1 or more");
  const PlantDescriptor d = model.descriptor(kind, 1000.0);
  if (d.measurements.size() != model.measurement_size() || d.commands.size() != model.command_size()) {
    throw ConfigError(where + ": its descriptor's channels differ from measurement_size() and command_size()");
  }
  for (const auto* channels : {&d.measurements, &d.commands}) {
    for (const ChannelDescriptor& c : *channels) {
      if (!is_name(c.name)) throw ConfigError(where + ": channel name '" + c.name.substr(0, 48) + "' " + name_rule);
      if (!is_unit(c.unit)) {
        throw ConfigError(where + ": channel " + c.name + ": unit '" + c.unit.substr(0, 16) + "' is not an SI unit written plainly (letters, digits, _: m_per_s)");
      }
    }
  }
  for (const std::string& t : model.truth_names()) {
    if (!is_name(t)) throw ConfigError(where + ": truth name '" + t.substr(0, 48) + "' " + name_rule);
  }
  std::set<std::string> columns;
  for (const std::string& c : sample_column_names(model, d)) {
    if (!columns.insert(c).second) throw ConfigError(where + ": two columns of samples.csv would be named " + c);
    for (const char* note : kSamplesMatNotes) {
      if (c == note) throw ConfigError(where + ": a column of samples.csv would be named " + c + ", which samples.mat uses for its notes");
    }
  }
}

}  // namespace

std::unique_ptr<PlantModel> make_plugin_plant(const UserCodeSource& source, const std::string& file) {
  auto* create = reinterpret_cast<hilnet_plant_plugin_create_fn*>(load_plugin_factory(source, file, kPlantPlugin));
  const std::string where = file + ": " + source.path_key + ": " + source.path;
  std::unique_ptr<PlantModel> model;
  try {
    model.reset(create(ConfigNode(&source.params, file, source.params_path)));
  } catch (const ConfigError&) {
    throw;  // names the file and key already
  } catch (const std::exception& e) {
    throw ConfigError(where + ": creating the plant failed: " + e.what());
  } catch (...) {
    throw ConfigError(where + ": creating the plant threw something that is not a std::exception");
  }
  if (!model) throw ConfigError(where + " made no plant");
  const std::string kind = model->kind();
  if (!is_name(kind)) throw ConfigError(where + ": kind() '" + kind.substr(0, 48) + "' is not a name (a-z, 0-9, _, from a letter; at most 48)");
  if (kind == "bearing" || kind == "stepper" || kind == "stage" || kind == "plugin") {
    throw ConfigError(where + ": kind() '" + kind + "' is a built-in plant's name; built-in controllers would take it for that plant");
  }
  check_model(*model, kind, where);
  return model;
}

}  // namespace hilnet
