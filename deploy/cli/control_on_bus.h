// hilnet control over a CAN bus (a run with transport: socketcan): the same
// actions as over DDS but parameter sets, as management frames in the spirit
// of CANopen's NMT, taking effect at the nodes' next sample; statuses are the
// nodes' heartbeats. The bus carries node ids, not names: the run's scenario
// says which controller is which node. Not real-time safe.
#pragma once

#include "deploy/cli/control_command.h"

namespace hilnet {

// Prints the outcome; returns the exit code (0 ok, 1 no answer or refused, 2 bad input).
int run_control_on_bus(const ControlOptions& o, const Scenario& s);

}  // namespace hilnet
