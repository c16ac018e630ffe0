// The iceoryx broker (iox-roudi) that Cyclone DDS's shared memory needs
// (dds.data_sharing over transport: cyclonedds). Not real-time safe.
#pragma once

#include "deploy/cli/process_runner.h"

#include <memory>
#include <string>

namespace hilnet {

// iceoryx 2.0 allows one broker per machine (fixed names in /dev/shm and
// /tmp), so a run that needs one takes a machine-wide lock, starts its own
// and stops it when it ends; a second such run waits for the first (up to
// wait_for_lock_s). The broker dies with the process that started it.
// Construct it before the processes that use it and destroy it after them:
// stopping, iox-roudi signals every process still registered with it.
class IceoryxBroker {
 public:
  // The broker's output goes to log_path. Waits up to wait_for_lock_s for
  // another run's broker to end; throws std::runtime_error if that or the
  // broker's start fails.
  explicit IceoryxBroker(const std::string& log_path, double wait_for_lock_s = 900.0);
  ~IceoryxBroker();
  IceoryxBroker(const IceoryxBroker&) = delete;
  IceoryxBroker& operator=(const IceoryxBroker&) = delete;

 private:
  void start(const std::string& log, double wait_for_lock_s);

  int lock_fd_ = -1;
  std::unique_ptr<ChildProcess> roudi_;
};

}  // namespace hilnet
