#include "controller_client/law_registry.h"

#include "controller_client/bearing_control.h"
#include "controller_client/controller_config.h"
#include "controller_client/lqg_control.h"
#include "controller_client/mimo_lead_lag.h"
#include "controller_client/plugin_law.h"
#include "controller_client/python_law.h"
#include "controller_client/stage_control.h"
#include "controller_client/user_law_adapter.h"

namespace hilnet {

namespace {

std::unique_ptr<ControlLaw> make_bearing(const ControllerSettings& s, const PlantDescriptor& plant) {
  BearingControlSettings b = s.bearing;
  b.type = s.type;
  return std::make_unique<BearingControl>(b, s.reference, plant);
}

std::unique_ptr<ControlLaw> make_mimo_lead_lag(const ControllerSettings& s, const PlantDescriptor& plant) {
  return std::make_unique<MimoLeadLag>(s.mimo, s.reference, plant);
}

std::unique_ptr<ControlLaw> make_lqg(const ControllerSettings& s, const PlantDescriptor& plant) {
  return std::make_unique<LqgControl>(s.lqg, s.reference, plant);
}

std::unique_ptr<ControlLaw> make_stage(const ControllerSettings& s, const PlantDescriptor& plant) {
  return std::make_unique<StageControl>(s.stage, s.reference, plant);
}

template <std::unique_ptr<UserLaw> (*make_user_law)(const ControllerSettings&, const UserLawContext&)>
std::unique_ptr<ControlLaw> make_adapted(const ControllerSettings& s, const PlantDescriptor& plant) {
  return std::make_unique<UserLawAdapter>(make_user_law(s, user_law_context(plant, s.reference)), s.reference, plant);
}

// The registry: one line per kind of law.
const LawKind kLawKinds[] = {
    {"lead_lag", parse_bearing_lead_lag, make_bearing},
    {"feedback_linearization", parse_bearing_lead_lag, make_bearing},
    {"sliding", parse_sliding, make_bearing},
    {"mimo_lead_lag", parse_mimo_lead_lag, make_mimo_lead_lag},
    {"lqg", parse_lqg, make_lqg},
    {"stage_lqr_lqg", parse_stage_control, make_stage},
    {"plugin", parse_plugin, make_adapted<make_plugin_law>},
    {"python", parse_python, make_adapted<make_python_law>},
};

}  // namespace

const LawKind& law_kind(const std::string& type) {
  for (const auto& k : kLawKinds) {
    if (type == k.type) return k;
  }
  throw ConfigError("no control law of type '" + type + "'");
}

std::vector<std::string> law_type_names() {
  std::vector<std::string> names;
  for (const auto& k : kLawKinds) names.emplace_back(k.type);
  return names;
}

}  // namespace hilnet
