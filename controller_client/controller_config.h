// Controller settings from a controller file (deploy/controllers/*.yaml). Not real-time safe.
#pragma once

#include "common/config_node.h"
#include "controller_client/controller_core.h"

namespace hilnet {

// Reads a controller file's tree; `node.file()` names the file in messages.
// The common keys (type, name, source, sample_rate_hz) are read here, the
// rest by the parser its type registers (controller_client/law_registry.cc).
void parse_controller_params(ConfigNode node, ControllerSettings& out);
// Why a live request (hilnet control set, tunings:) may not set this dotted
// key of a controller file's tree ("" when it may): the key must name an
// existing number or boolean through plain names, and never what the law is
// or which code runs it (type, name, sample_rate_hz, library, module, class).
std::string tuning_problem(const nlohmann::json& params, const std::string& key);

// Reads the scenario's `reference:` section.
ReferenceSettings parse_reference(ConfigNode node);

// The built-in laws' own keys, after the common ones (for the registry).
void parse_bearing_lead_lag(ConfigNode& n, ControllerSettings& s);  // lead_lag, feedback_linearization
void parse_sliding(ConfigNode& n, ControllerSettings& s);
void parse_mimo_lead_lag(ConfigNode& n, ControllerSettings& s);
void parse_lqg(ConfigNode& n, ControllerSettings& s);
void parse_stage_control(ConfigNode& n, ControllerSettings& s);

}  // namespace hilnet
