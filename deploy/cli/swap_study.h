// study: swap — a scenario with a scheduled swap, run three times: without
// the swap, with it, and with it but without bumpless initialisation; reports
// how far each swap run strays from the run without it. Not real-time safe.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hilnet {

std::size_t check_swap_study(const std::string& path, const std::vector<std::string>& overrides);
nlohmann::json run_swap_study(const std::string& path, const std::vector<std::string>& overrides,
                              const std::string& out_dir);

}  // namespace hilnet
