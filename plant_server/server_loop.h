// The plant server's loops. The plant owns time: sample k is taken at t_k = k T.
#pragma once

#include "plant_server/plant_session.h"
#include "transport/link_emulator.h"
#include "transport/transport.h"

#include <atomic>
#include <cstdint>
#include <vector>

namespace hilnet {

struct LockstepSettings {
  double latency_s = 30e-6;         // d: the answer to sample k is applied at t_k + d
  double reply_timeout_s = 1.0;     // wall time to wait for an answer before declaring the peer lost
  double resend_interval_s = 0.05;  // re-publish a measurement nobody answered (best effort)
  // Poll for the answer this long before blocking on it: the plant has
  // nothing else to do meanwhile, and waking from a blocked wait costs 15-30
  // us on this kind of machine, a third of the exchange. 0: block at once.
  double answer_spin_s = 150e-6;
};

struct RealtimeLoopSettings {
  bool actuate_on_arrival = true;   // false: commands take effect at the next sample
  double start_delay_s = 0.2;       // warm-up between discovery and t_0 (see warm_up_link)
  // Timer wake-ups on a VM come 50-90 us late; sleeping until t_k - spin and
  // spinning the rest takes the sample on time at the cost of that much CPU.
  double spin_before_sample_s = 50e-6;
};

// Lockstep's view of the controller: send sample k, get the command answering k.
class LockstepPeer {
 public:
  virtual ~LockstepPeer() = default;
  virtual void send(const Measurement& m) noexcept = 0;
  // Blocks (wall time) up to timeout_s for the command answering seq.
  virtual bool receive(uint64_t seq, double timeout_s, Command& c) noexcept = 0;
};

// Lockstep over a transport endpoint.
class EndpointLockstepPeer final : public LockstepPeer {
 public:
  EndpointLockstepPeer(PlantEndpoint& endpoint, const LockstepSettings& settings)
      : endpoint_(endpoint), resend_interval_s_(settings.resend_interval_s), answer_spin_s_(settings.answer_spin_s) {}
  void send(const Measurement& m) noexcept override;
  bool receive(uint64_t seq, double timeout_s, Command& c) noexcept override;

 private:
  PlantEndpoint& endpoint_;
  double resend_interval_s_;
  double answer_spin_s_;
  Measurement last_;
};

// Simulated time; deterministic. Returns when all samples are taken or stop is set.
// `link` adds delay, jitter and loss on both paths (simulated time).
void run_lockstep(PlantSession& session, LockstepPeer& peer, const LockstepSettings& settings,
                  const LinkSettings& link, const std::atomic<bool>& stop) noexcept;

struct RealtimeLoopStats {
  int64_t t0_ns = 0;               // CLOCK_MONOTONIC of t_0
  int64_t max_wake_lag_ns = 0;     // how late the loop woke for a sample
  uint64_t overruns = 0;           // stalls of the emulator itself past a period
  int64_t paused_ns = 0;           // emulated time held still over them, in all
  // The first pauses: {wall time after t0_ns when it ended, its length}, so
  // that a wall-clock event (a kill) can be put on the plant's clock.
  std::vector<std::pair<int64_t, int64_t>> pauses;
};

// Real time on CLOCK_MONOTONIC with absolute deadlines; commands applied on arrival.
// Exchanges warm-up traffic with the controllers (one measurement per
// millisecond) for duration_s, and on until `answerers` controllers have
// answered or give_up_s has passed; returns how many answered. Matching is
// one-sided: the plant can see a controller's writer while that writer does
// not yet see the plant's reader (seen across vendors), and a loop started
// then runs without its commands. Not real-time safe.
int warm_up_link(PlantEndpoint& endpoint, double duration_s, int answerers, double give_up_s);

// t0_ns is the CLOCK_MONOTONIC time of sample 0.
// `link` holds packets back on top of the transport's own latency.
RealtimeLoopStats run_realtime(PlantSession& session, PlantEndpoint& endpoint,
                               const RealtimeLoopSettings& settings, const LinkSettings& link, int64_t t0_ns,
                               const std::atomic<bool>& stop) noexcept;

}  // namespace hilnet
