// What a controller's real-time loop and its control thread share. Every
// member is lock-free: the loop never waits on the control thread.
#pragma once

#include "controller_client/controller_core.h"
#include "transport/domain_types.h"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace hilnet {

// A role the loop takes at the first sample whose seq is at least at_seq;
// with only_if_active, only if it is the active controller then (handing over).
struct RoleChange {
  uint64_t at_seq = 0;
  ControllerRole role = ControllerRole::kActive;
  bool only_if_active = false;
  // An activation's new ownership strength (0: unchanged). It goes out with
  // the commands from at_seq on, not before: a standby publishes every
  // sample, and a raised strength would take the plant early.
  uint32_t strength = 0;
  // An activation without bumpless transfer: the law, freshly built off the
  // loop, that takes over as constructed, unblended. The loop retires it if
  // the change changes nothing (the controller is active already then); the
  // control thread owns it meanwhile.
  ControllerCore* fresh = nullptr;
};

class ControlBoard {
 public:
  static constexpr std::size_t kStepWindow = 1024;

  explicit ControlBoard(ControllerRole initial) : role(static_cast<uint32_t>(initial)) {}

  // Control thread: queue a role change. False when all slots are taken.
  bool post_role_change(const RoleChange& c) noexcept {
    for (auto& slot : changes_) {
      if (slot.full.load(std::memory_order_acquire)) continue;
      slot.change = c;
      slot.full.store(true, std::memory_order_release);
      return true;
    }
    return false;
  }
  // Loop: the earliest queued role change due at seq, if any. Real-time safe
  // (a scan of a fixed array; requests may be queued in any order).
  bool take_due_role_change(uint64_t seq, RoleChange& out) noexcept {
    Slot* due = nullptr;
    for (auto& slot : changes_) {
      if (!slot.full.load(std::memory_order_acquire) || slot.change.at_seq > seq) continue;
      if (due == nullptr || slot.change.at_seq < due->change.at_seq) due = &slot;
    }
    if (due == nullptr) return false;
    out = due->change;
    due->full.store(false, std::memory_order_release);
    return true;
  }

  // Control thread: new parameters, designed off the loop, to take effect at
  // sample at_seq (0: the next). False while the loop has not yet taken the
  // previous ones.
  bool post_core(ControllerCore* next, uint64_t at_seq = 0) noexcept {
    if (posted_.load(std::memory_order_acquire) != nullptr) return false;
    posted_at_seq_.store(at_seq, std::memory_order_relaxed);
    ControllerCore* expected = nullptr;
    return posted_.compare_exchange_strong(expected, next, std::memory_order_acq_rel);
  }
  bool core_pending() const noexcept { return posted_.load(std::memory_order_acquire) != nullptr; }
  // Loop: the posted core once its sample `seq` is due. Real-time safe.
  ControllerCore* take_posted(uint64_t seq) noexcept {
    if (posted_.load(std::memory_order_acquire) == nullptr || posted_at_seq_.load(std::memory_order_relaxed) > seq) {
      return nullptr;
    }
    return posted_.exchange(nullptr, std::memory_order_acq_rel);
  }
  // Loop: hands back the core take_posted's replaced, once the loop is done
  // with it (the new one continues its state first); the control thread
  // deletes it. Handed back any earlier, it could be deleted while read.
  void retire(ControllerCore* replaced) noexcept { retired_.store(replaced, std::memory_order_release); }
  // Control thread: the core the loop let go of, to delete it there.
  ControllerCore* take_retired() noexcept { return retired_.exchange(nullptr, std::memory_order_acq_rel); }

  // Loop: one step's compute time, for the status. Real-time safe.
  void note_step(int64_t ns) noexcept {
    const uint64_t n = steps.fetch_add(1, std::memory_order_relaxed);
    step_ns_[n % kStepWindow].store(static_cast<int32_t>(ns > INT32_MAX ? INT32_MAX : ns), std::memory_order_relaxed);
  }
  int32_t step_ns(std::size_t i) const noexcept { return step_ns_[i].load(std::memory_order_relaxed); }

  // Written by the loop, read by the control thread.
  std::atomic<uint32_t> role;
  std::atomic<uint32_t> strength{0};  // sent with every command; changed at a role change's sample
  std::atomic<uint64_t> steps{0};
  std::atomic<uint64_t> last_seq{kNoSeq};
  std::atomic<int64_t> last_sample_wall_ns{0};
  std::atomic<uint64_t> core_switched_at_seq{kNoSeq};  // the sample new parameters took effect

 private:
  struct Slot {
    RoleChange change;
    std::atomic<bool> full{false};
  };
  std::array<Slot, 64> changes_{};
  std::atomic<ControllerCore*> posted_{nullptr};
  std::atomic<uint64_t> posted_at_seq_{0};
  std::atomic<ControllerCore*> retired_{nullptr};
  std::array<std::atomic<int32_t>, kStepWindow> step_ns_{};
};

}  // namespace hilnet
