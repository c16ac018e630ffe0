// study: failover — the failover scenario run `kills` times (each kills the
// active controller); reports the takeover time in samples, p50 and max, and
// whether the target ever touched a pole face. Not real-time safe.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hilnet {

std::size_t check_failover_study(const std::string& path, const std::vector<std::string>& overrides);
nlohmann::json run_failover_study(const std::string& path, const std::vector<std::string>& overrides,
                                  const std::string& out_dir);

}  // namespace hilnet
