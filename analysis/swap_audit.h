// Did each scheduled swap happen? Read from the plant's log of takeovers: a
// swap is honoured when its target owns the plant at the end of a window
// after the swap's time (it took the plant, or held it already, and kept it). Takeovers no swap explains (failovers after a stall or a
// death) are counted apart.
#pragma once

#include "run/scenario.h"

#include <nlohmann/json.hpp>

#include <optional>

namespace hilnet {

constexpr double kSwapWindowS = 0.1;

// takeovers: the plant's list [{t_s, from_id, to_id, samples}]; safe_from_s:
// when the plant went to its safe state (it takes no commands after), or < 0.
nlohmann::json swap_audit(const Scenario& s, const nlohmann::json& takeovers, double safe_from_s);

// The hand-over away from the controller `from_id` after a fault (a kill, a
// cut link) at fault_s: how many samples went without a fresh command. The
// fault's time is taken by the orchestrator, which polls every 2 ms, so a
// hand-over up to 5 ms before it counts too. Empty: no hand-over.
std::optional<uint64_t> takeover_after_fault(const nlohmann::json& takeovers, int64_t from_id, double fault_s);

}  // namespace hilnet
