// study: fidelity — the stepper's exposure figure under the assumptions a
// simulation of the thesis could have made: every controller under every
// friction model (one run each), each run's exposure RMS evaluated in every
// window placement, next to the thesis's figure. Not real-time safe.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hilnet {

std::size_t check_fidelity_study(const std::string& path, const std::vector<std::string>& overrides);
nlohmann::json run_fidelity_study(const std::string& path, const std::vector<std::string>& overrides,
                                  const std::string& out_dir);
std::string human_fidelity_summary(const nlohmann::json& j, const std::string& out_dir);

}  // namespace hilnet
