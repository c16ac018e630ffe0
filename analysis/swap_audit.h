// Did each scheduled swap happen? Read from the plant's log of takeovers: a
// swap is honoured when its target owns the plant at the end of a window
// after the swap's time (it took the plant, or held it already, and kept it). Takeovers no swap explains (failovers after a stall or a
// death) are counted apart.
#pragma once

#include "analysis/samples_table.h"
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
// fault's time is taken by the orchestrator, which sleeps until it (its
// wake can come a millisecond late), so a hand-over up to 5 ms before it
// counts too. Empty: no hand-over.
std::optional<uint64_t> takeover_after_fault(const nlohmann::json& takeovers, int64_t from_id, double fault_s);

// How smooth a hand-over at handover_s was, from the run's own samples: the
// largest step of any commanded channel across the hand-over sample against
// the largest step over window_s before it, and the peak |reference - y| of
// the first measured channel over window_s after it against window_s before.
// A bumpless hand-over keeps both pairs alike. Null when the log does not
// hold the window.
nlohmann::json handover_bump(const SamplesTable& t, double handover_s, double window_s);

}  // namespace hilnet
