#include "controller_client/plugin_law.h"

#include "controller_client/user_law_adapter.h"

namespace hilnet {

namespace {

constexpr PluginSymbols kControllerPlugin{"controller", "HILNET_CONTROLLER_PLUGIN", "hilnet_plugin_abi_version",
                                          "hilnet_plugin_create", HILNET_PLUGIN_ABI_VERSION};

}  // namespace

void parse_plugin(ConfigNode& n, ControllerSettings& s) {
  read_user_code_source(n, "library", s.user);
  n.finish();
}

std::unique_ptr<UserLaw> make_plugin_law(const ControllerSettings& s, const UserLawContext& context) {
  auto* create = reinterpret_cast<hilnet_plugin_create_fn*>(load_plugin_factory(s.user, s.file, kControllerPlugin));
  std::unique_ptr<UserLaw> law;
  try {
    law.reset(create(ConfigNode(&s.user.params, s.file, s.user.params_path), context));
  } catch (const std::exception&) {
    throw;
  } catch (...) {
    throw ConfigError(s.file + ": library: " + s.user.path + ": creating the law threw something that is not a std::exception");
  }
  if (!law) throw ConfigError(s.file + ": library: " + s.user.path + " made no law");
  return law;
}

}  // namespace hilnet
