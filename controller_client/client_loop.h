// The controller process's loop: wait for a measurement, step, publish.
#pragma once

#include "controller_client/controller_core.h"
#include "transport/transport.h"

#include <atomic>
#include <cstdint>
#include <vector>

namespace hilnet {

struct ClientStats {
  uint64_t steps = 0;
  uint64_t repeats = 0;            // lockstep re-sends answered from the cached command
  std::vector<int64_t> step_ns;    // pre-sized: the loop never allocates
  int64_t max_gap_ns = 0;          // longest wall time between two steps
  // Longest time the loop was held up by something other than waiting for
  // data: a timed wait that returned after its deadline, or a long pass through
  // the loop body. Large values mean the process got no CPU (a host stall);
  // a long step gap with a short stall means the measurements did not arrive.
  int64_t max_stall_ns = 0;
  bool plant_finished = false;
  bool idle_exit = false;
};

// Runs until the plant reports it finished, no measurement came for idle_exit_s,
// or stop is set. Not real-time safe to call; the loop inside is.
ClientStats run_client(ControllerCore& core, ControllerEndpoint& endpoint, double idle_exit_s,
                       std::size_t expected_steps, const std::atomic<bool>& stop);

}  // namespace hilnet
