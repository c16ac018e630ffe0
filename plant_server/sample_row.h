// One sample's row of the plant's log, packed for the plant at hand. A record
// sized for 16 channels each way was 700 bytes a sample; the bearing's row is
// 19 doubles (152 bytes), and memory traffic (the kernel zeroing pages for the
// log) is what a long in-process run spent most of its time on.
#pragma once

#include "plant_server/plant_model.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace hilnet {

// Where each field sits in a row (offsets in doubles). Counts, flags and
// nanoseconds are stored as doubles: exact below 2^53.
struct SampleLayout {
  SampleLayout(std::size_t measurement_count, std::size_t command_count, std::size_t truth_count) noexcept
      : measurements(measurement_count),
        commands(command_count),
        references(std::min(measurement_count, kMaxReferences)),
        truths(truth_count),
        counts(1),
        applied_at_sample(counts + measurements),
        commanded(applied_at_sample + commands),
        applied(commanded + commands),
        reference(applied + commands),
        signals(reference + references),
        truth(signals + kMaxSignals),
        latency_ns(truth + truths),
        publish_lag_ns(latency_ns + 1),
        flags(publish_lag_ns + 1),
        controller(flags + 1),
        width(controller + 1) {}

  std::size_t measurements, commands, references, truths;
  static constexpr std::size_t t_s = 0;
  std::size_t counts, applied_at_sample, commanded, applied, reference, signals, truth;
  std::size_t latency_ns, publish_lag_ns, flags, controller;
  std::size_t width;
};

// A logged sample, read-only: what the plant sensed at t_k and what answered it.
class SampleView {
 public:
  SampleView(const double* row, const SampleLayout& layout) noexcept : row_(row), l_(&layout) {}

  double t_s() const noexcept { return row_[SampleLayout::t_s]; }
  int32_t counts(std::size_t j) const noexcept { return static_cast<int32_t>(row_[l_->counts + j]); }
  // What the actuators held when sample k was taken.
  double applied_at_sample(std::size_t j) const noexcept { return row_[l_->applied_at_sample + j]; }
  // The command answering k, as sent, and as realised (clamped, quantised).
  double commanded(std::size_t j) const noexcept { return row_[l_->commanded + j]; }
  double applied(std::size_t j) const noexcept { return row_[l_->applied + j]; }
  // The answer's reference for measurement j < layout.references.
  double reference(std::size_t j) const noexcept { return row_[l_->reference + j]; }
  double signal(std::size_t j) const noexcept { return row_[l_->signals + j]; }  // the controller's internals
  double truth(std::size_t j) const noexcept { return row_[l_->truth + j]; }
  // t_applied - t_k on the plant's clock; -1: never applied.
  int64_t latency_ns() const noexcept { return static_cast<int64_t>(row_[l_->latency_ns]); }
  // How late after t_k the measurement went out (real time).
  int64_t publish_lag_ns() const noexcept { return static_cast<int64_t>(row_[l_->publish_lag_ns]); }
  uint32_t flags() const noexcept { return static_cast<uint32_t>(row_[l_->flags]); }
  // The controller id whose command the actuators held when k was taken (0: none yet).
  uint32_t controller_id() const noexcept { return static_cast<uint32_t>(row_[l_->controller]); }
  const SampleLayout& layout() const noexcept { return *l_; }

 private:
  const double* row_;
  const SampleLayout* l_;
};

}  // namespace hilnet
