// The controller process's loop: wait for a measurement, step, publish, in
// the role the control thread sets (active, standby, shadow).
#pragma once

#include "controller_client/control_board.h"
#include "controller_client/controller_core.h"
#include "transport/transport.h"

#include <atomic>
#include <cstdint>
#include <vector>

namespace hilnet {

struct ClientSettings {
  double idle_exit_s = 2.0;
  std::size_t expected_steps = 0;   // pre-sizes the step-time record
  double period_s = 2e-4;
  // Bumpless takeover: a shadow computes warm on every sample; at takeover a
  // law with integrating state matches it to the applied values, and the first
  // commands are blended from the applied values into its own with this time
  // constant. Off: the shadow stays as constructed and starts from rest then.
  // A standby always tracks the applied values (it publishes all along).
  bool bumpless = true;
  double blend_time_constant_s = 0.001;
  // A plant status "finished" ends the loop only once no new measurement has
  // followed it for this long: the plant sends nothing after its last sample,
  // while a forged status mid-run is followed by the next sample at once.
  double finished_grace_s = 0.05;
};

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
  uint64_t takeovers = 0;          // times this controller took control
  uint64_t published = 0;          // commands sent (a shadow sends none)
  // Samples the plant took that this loop never saw (real time: it was
  // late; lockstep delivers every one, so a shadow's state is the same on
  // every run).
  uint64_t samples_missed = 0;
  // Inputs the loop did not trust (docs/security.md): a measurement whose seq
  // jumped further ahead than the time since the last one allows, or went
  // back, and a "finished" status that measurements contradicted.
  uint64_t measurements_refused = 0;
  // Times the loop started over from the plant's stream because the sample it
  // was anchored on had been a forgery (a seq jump inside the accepted window).
  uint64_t seq_resyncs = 0;
  uint64_t finished_statuses_refused = 0;
  bool plant_finished = false;
  bool idle_exit = false;
  bool exited_on_request = false;
  // The law could not step (controller_client/control_law.h: failure()); the
  // loop stopped at that sample without answering it.
  std::string law_failure;
  uint64_t law_failed_at_seq = kNoSeq;
};

// Runs until the plant reports it finished, no measurement came for
// idle_exit_s, the control thread set the role "exiting", or stop is set.
// `core` may be replaced through the board between samples. Not real-time
// safe to call; the loop inside is.
ClientStats run_client(ControllerCore* core, ControllerEndpoint& endpoint, const ClientSettings& settings,
                       ControlBoard& board, const std::atomic<bool>& stop);

}  // namespace hilnet
