// The listener path (DdsWake::kListener): samples taken on the middleware's
// receive thread the moment they arrive. The plant's commands are stamped
// with that moment and handed to the plant thread through a fixed ring (the
// plant thread may wake later; the stamp says when the data was on this host,
// which is when an emulated D/A latches it, plant_server/server_loop.cc). The
// controller's measurements go straight to its loop's handler, which answers
// from the receive thread. Internal to transport/.
#pragma once

#include "common/realtime_thread.h"
#include "transport/data_signal.h"
#include "transport/transport.h"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>

namespace hilnet {

// One producer (the receive thread), one consumer (the loop thread).
// Real-time safe; a full ring drops the newest and counts it.
template <typename T, std::size_t N = 64>
class Arrivals {
 public:
  // Receive thread: stamp, queue, wake the loop thread.
  void arrive(T sample) noexcept {
    sample.received_ns = monotonic_ns();
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == N) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    ring_[head % N] = sample;
    head_.store(head + 1, std::memory_order_release);
    signal_.notify();
  }
  // Loop thread: the oldest queued sample; false when none.
  bool take(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = ring_[tail % N];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  bool wait(int64_t deadline_ns) noexcept { return signal_.wait(deadline_ns); }
  uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::array<T, N> ring_{};
  std::atomic<std::size_t> head_{0};
  std::atomic<std::size_t> tail_{0};
  std::atomic<uint64_t> dropped_{0};
  DataSignal signal_;
};

// Hands measurements taken on the receive thread to the controller loop's
// handler. The lock is held across the call so that detaching waits for a
// call under way; uncontended otherwise (one receive thread delivers).
class MeasurementRelay {
 public:
  void attach(MeasurementHandler* handler) {
    std::lock_guard lock(mutex_);
    handler_ = handler;
  }
  // Receive thread. Before a handler is attached, samples are dropped (the
  // loop has not started).
  void deliver(const Measurement& m) noexcept {
    std::lock_guard lock(mutex_);
    if (handler_ != nullptr) handler_->on_measurement(m);
  }

 private:
  std::mutex mutex_;
  MeasurementHandler* handler_ = nullptr;
};

}  // namespace hilnet
