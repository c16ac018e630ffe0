// What each process of a run was granted, read from outside once its loop
// runs: every thread's scheduling policy, priority and CPU, and the memory
// the process locked (VmLck). summary.json's "threads": nothing silently
// runs as an ordinary process. Not real-time safe.
#pragma once

#include "common/realtime_thread.h"

#include <nlohmann/json.hpp>

#include <string>
#include <sys/types.h>
#include <vector>

namespace hilnet {

struct WatchedProcess {
  std::string name;            // "plant", "controller NAME"
  pid_t pid = 0;
  RealtimeSettings asked;      // what the scenario asked for its loop thread
};

// Per process: its loop thread (the main thread) and every other thread (the
// middleware's and helpers': Fast DDS 2.9 names none of them, so each is
// shown with the kernel function it waits in), and VmLck.
nlohmann::json thread_table_json(const std::vector<WatchedProcess>& processes);

}  // namespace hilnet
