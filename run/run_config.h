// What plant_server and controller_client both do first: read the resolved run
// configuration hilnet wrote, and derive their DDS options. Not real-time safe.
#pragma once

#include "run/scenario.h"
#include "transport/fastdds/fastdds_transport.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace hilnet {

// The SHA-256 of `text`, as 64 hex digits.
std::string sha256_hex(const std::string& text);

// Reads the run configuration once and parses what it read. With
// `expected_sha256` (what hilnet run passes its children) the bytes must
// hash to it: a configuration swapped between hilnet run's write and this
// read (another program code could be named in it) is refused, naming the
// file.
Scenario load_run_config(const std::string& path, const std::string& expected_sha256 = "");

inline DdsOptions dds_options(const Scenario& s, int domain) {
  DdsOptions o;
  o.domain_id = domain;
  o.instance = s.instance;
  // DEADLINE runs on wall time. In real time it is a few periods: the plant's
  // exclusive ownership passes to the next writer that soon after the owner
  // goes quiet (failover). In lockstep, wall time per sample varies with the
  // machine, so a period-sized deadline would hand control back and forth at
  // random; there it outlasts the plant's re-sends, and a standby takes over
  // only from a controller that stopped answering.
  o.command_deadline_s = s.mode == RunMode::kLockstep ? std::max(s.command_deadline_periods / s.sample_rate_hz,
                                                         4.0 * s.lockstep.resend_interval_s)
                                              : s.command_deadline_periods / s.sample_rate_hz;
  o.failover_command_qos = s.failover_command_qos;
  o.data_sharing = s.data_sharing;
  o.wake = s.dds_wake;
  // A lone controller is the one the plant waits for: the plant re-sends a
  // sample until it is answered, so best effort loses nothing, and Fast DDS's
  // reliable writer halves lockstep's throughput (1.6-1.8 against 3.0-3.1 x
  // real time, bearing, listener wake, interleaved runs here).
  o.every_measurement = s.mode == RunMode::kLockstep && s.controllers.size() > 1;
  if (s.security.enabled) {
    // Fail closed: a secured scenario never falls back to an open participant.
    if (s.security.dir.empty()) {
      throw std::runtime_error(s.file + ": security: on, but no security.dir (hilnet run makes one per run; a deployment "
                               "names its artefacts, docs/deploy.md)");
    }
    o.security_dir = s.security.dir;
  }
  return o;
}

}  // namespace hilnet
