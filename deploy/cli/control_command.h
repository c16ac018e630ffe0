// hilnet control: what an operator does with a running plant's controllers.
// Not real-time safe; talks to them over Fast DDS.
#pragma once

#include "run/scenario.h"
#include "transport/transport.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hilnet {

struct ControlOptions {
  std::string action;                 // list | activate | standby | shadow | exit | set
  std::string plant;                  // the plant's instance name (topics hilnet/<plant>/...)
  std::string controller;             // the target (all but list)
  std::vector<std::string> settings;  // set: key=value ...
  std::string previous = "standby";   // activate: what the active controller becomes
  int domain = 0;
  double listen_s = 3.0;              // gather statuses at least this long (discovery takes 1-2 s here)
  double lead_s = 0.05;               // activate: hand over this long after the request
  double timeout_s = 10.0;
  bool json = false;
  std::string dds_profile;            // this host's Fast DDS profile (hilnet dds-profile); empty: loopback
  // The run's DDS vendor. Unsecured, either reaches either; secured, Fast DDS
  // 2.9 and Cyclone DDS 0.10 fail each other's handshake (docs/security.md).
  TransportKind transport = TransportKind::kFastDds;
  // A secured run (security: on): the run's security directory and the
  // identity to act as, which must hold the operator role's permissions.
  std::string security_dir;
  std::string identity = "operator";
};

// Prints the outcome; returns the process exit code (0 ok, 1 refused or no answer).
int run_control(const ControlOptions& o);

// Role changes happen at a sample every controller agrees on: lead_s from
// now, counted from the plant's newest sample `seq` as its telemetry told it
// at taken_ns (CLOCK_MONOTONIC); the plant went on sampling since.
// None when the telemetry's period is not a plausible sample period
// (finite, 1 us to 1 s) or its seq is beyond any run.
std::optional<uint64_t> agreed_sample(uint64_t seq, int64_t taken_ns, double period_s, double lead_s);

}  // namespace hilnet
