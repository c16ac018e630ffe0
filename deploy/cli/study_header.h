// The keys every study file starts with. Not real-time safe.
#pragma once

#include "common/config_node.h"

#include <filesystem>
#include <string>

namespace hilnet {

struct StudyHeader {
  std::string name;  // scenario: the study's name
  std::string base;  // the scenario file its runs start from, beside the study
};

// Reads study (must be `kind`), scenario, description and base; the caller
// reads its own keys from n and finishes it.
inline StudyHeader read_study_header(ConfigNode& n, const std::string& path, const std::string& kind) {
  StudyHeader h;
  n.required_text("study", {kind});
  h.name = n.required_text("scenario");
  n.text("description", "");
  h.base = (std::filesystem::path(path).parent_path() / n.required_text("base")).string();
  if (!std::filesystem::is_regular_file(h.base)) n.fail("base", "no scenario file " + h.base);
  return h;
}

}  // namespace hilnet
