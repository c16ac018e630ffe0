// Every kind of control law hilnet can run, in one table (law_registry.cc):
// a controller file's `type` names one. Adding a law is its own files plus
// one line there. Not real-time safe.
#pragma once

#include "common/config_node.h"
#include "controller_client/control_law.h"
#include "controller_client/controller_core.h"

#include <memory>
#include <string>
#include <vector>

namespace hilnet {

struct LawKind {
  const char* type;
  // Reads the law's own keys (the common ones are read) into s; throws
  // ConfigError naming the file and key. Cheap: every process that reads the
  // run configuration parses every law, the plant's too; designs and user
  // code run in make.
  void (*parse)(ConfigNode& n, ControllerSettings& s);
  // Designs the law for this plant; throws std::invalid_argument when it does not fit.
  std::unique_ptr<ControlLaw> (*make)(const ControllerSettings& s, const PlantDescriptor& plant);
};

// The kind of that type; throws ConfigError for an unknown one.
const LawKind& law_kind(const std::string& type);
std::vector<std::string> law_type_names();

}  // namespace hilnet
