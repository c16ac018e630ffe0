#include "plant_server/telemetry.h"

#include "common/percentile.h"
#include "plant_server/latency_tally.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fcntl.h>
#include <unistd.h>
#include <utility>

namespace hilnet {

namespace {

// The project's nearest-rank rule (common/percentile.h), in place on scratch.
double percentile_us(std::vector<int64_t>& v, double q) {
  if (v.empty()) return 0.0;
  const auto at = v.begin() + static_cast<std::ptrdiff_t>(nearest_rank_index(q, v.size()));
  std::nth_element(v.begin(), at, v.end());
  return static_cast<double>(*at) * 1e-3;
}

}  // namespace

TelemetryPublisher::TelemetryPublisher(const PlantSession& session, const PlantDescriptor& descriptor,
                                       PlantEndpoint& endpoint, std::string progress_path)
    : session_(session),
      descriptor_(descriptor),
      endpoint_(endpoint),
      progress_path_(std::move(progress_path)),
      period_ns_(static_cast<int64_t>(std::llround(session.period_s() * 1e9))),
      last_second_ns_(static_cast<std::size_t>(std::max(1.0, std::round(1.0 / session.period_s())))),
      thread_([this] { run(); }) {
  scratch_.reserve(last_second_ns_.size());
}

TelemetryPublisher::~TelemetryPublisher() { stop(); }

void TelemetryPublisher::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void TelemetryPublisher::finish() {
  stop();
  publish(true);
}

void TelemetryPublisher::run() {
  const auto interval = std::chrono::duration<double>(kInterval_s);
  auto next = std::chrono::steady_clock::now();
  while (!stop_.load()) {
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(interval);
    std::this_thread::sleep_until(next);
    if (!stop_.load()) publish(false);
  }
}

void TelemetryPublisher::publish(bool finished) {
  const uint64_t published = session_.samples_published();
  const auto settle = static_cast<uint64_t>(std::ceil(kSettle_s / session_.period_s()));
  // Rows up to `end`: those the loop no longer writes an answer into.
  const uint64_t end = finished ? published : (published > settle ? published - settle : 0);
  // A ring log: the loop's next rows overwrite the oldest, so read no row
  // within `settle` of being overwritten; a ring shorter than twice that is
  // never read.
  const uint64_t rows = session_.log_rows();
  if (rows < 2 * settle) next_row_ = end;
  else if (published + settle > rows && next_row_ < published + settle - rows) next_row_ = published + settle - rows;
  const uint64_t first = next_row_;
  const SampleLayout& layout = session_.log_layout();
  Telemetry& t = message_;
  t.seq = published > 0 ? published - 1 : 0;
  t.samples_planned = session_.settings().samples;
  t.period_s = session_.period_s();
  t.measured_count = static_cast<uint32_t>(std::min({layout.measurements, kTelemetryChannels, descriptor_.measurements.size()}));
  t.applied_count = static_cast<uint32_t>(std::min(layout.commands, kTelemetryChannels));
  t.reference_count = static_cast<uint32_t>(std::min(layout.references, kTelemetryChannels));
  const uint64_t fresh = end > next_row_ ? end - next_row_ : 0;
  const uint64_t stride = std::max<uint64_t>(1, (fresh + kTelemetryPoints - 1) / kTelemetryPoints);
  t.point_count = 0;
  for (uint64_t k = next_row_; k < end; ++k) {
    const SampleView row = session_.logged(k);
    const int64_t latency = row.latency_ns();
    misses_ += LatencyTally::missed(latency, period_ns_) ? 1 : 0;
    last_second_ns_[ring_next_] = latency;
    ring_next_ = (ring_next_ + 1) % last_second_ns_.size();
    ring_filled_ = std::min(ring_filled_ + 1, last_second_ns_.size());
    t.active_controller_id = row.controller_id();
    t.state = (row.flags() & kFlagSafeState) != 0 ? PlantState::kSafe : PlantState::kRunning;
    if ((k - next_row_) % stride != 0 || t.point_count >= kTelemetryPoints) continue;
    const std::size_t p = t.point_count++;
    t.t_s[p] = row.t_s();
    for (std::size_t j = 0; j < t.measured_count; ++j) {
      const ChannelDescriptor& c = descriptor_.measurements[j];
      t.measured[p * kTelemetryChannels + j] = (row.counts(j) - c.offset_counts) * c.si_per_count;
    }
    for (std::size_t j = 0; j < t.applied_count; ++j) t.applied[p * kTelemetryChannels + j] = row.applied_at_sample(j);
    for (std::size_t j = 0; j < t.reference_count; ++j) t.reference[p * kTelemetryChannels + j] = row.reference(j);
  }
  counted_ += end > first ? end - first : 0;
  next_row_ = std::max(next_row_, end);
  if (finished) t.state = PlantState::kFinished;
  t.deadline_misses = misses_;
  t.samples_counted = counted_;
  // The last second: percentiles over the answered samples, and a histogram
  // in bins of a twentieth of the period whose last bin takes the rest.
  scratch_.clear();
  t.latency_counts.fill(0);
  t.latency_bin_us = static_cast<double>(period_ns_) * 1e-3 / 20.0;
  for (std::size_t i = 0; i < ring_filled_; ++i) {
    const int64_t latency = last_second_ns_[i];
    const double bin = latency < 0 ? kLatencyBins - 1 : static_cast<double>(latency) * 1e-3 / t.latency_bin_us;
    ++t.latency_counts[static_cast<std::size_t>(std::min<double>(kLatencyBins - 1, bin))];
    if (latency >= 0) scratch_.push_back(latency);
  }
  t.latency_p50_us = percentile_us(scratch_, 0.50);
  t.latency_p99_us = percentile_us(scratch_, 0.99);
  endpoint_.publish_telemetry(t);
  if (!progress_path_.empty() && (finished || ++messages_since_progress_ >= kMessagesPerProgress)) {
    messages_since_progress_ = 0;
    write_progress();
  }
}

void TelemetryPublisher::write_progress() const {
  const Telemetry& t = message_;
  const uint64_t published = session_.samples_published();
  char text[512];
  const int n = std::snprintf(text, sizeof text,
                              "{\"t_s\": %.6f, \"duration_s\": %.6f, \"samples\": %llu, \"latency_p50_us\": %.3f, "
                              "\"latency_p99_us\": %.3f, \"deadline_misses\": %llu, \"samples_counted\": %llu, "
                              "\"active_controller_id\": %u, \"finished\": %s}\n",
                              static_cast<double>(published) * t.period_s,
                              static_cast<double>(t.samples_planned) * t.period_s,
                              static_cast<unsigned long long>(published), t.latency_p50_us, t.latency_p99_us,
                              static_cast<unsigned long long>(t.deadline_misses),
                              static_cast<unsigned long long>(t.samples_counted), t.active_controller_id,
                              t.state == PlantState::kFinished ? "true" : "false");
  // A reader never sees half a file: write beside it, then rename over it.
  // Never through a link someone left in the run directory.
  const std::string tmp = progress_path_ + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) return;  // a progress line is a courtesy; the run goes on
  const bool written = ::write(fd, text, static_cast<std::size_t>(n)) == n;
  if (::close(fd) == 0 && written) std::rename(tmp.c_str(), progress_path_.c_str());
}

}  // namespace hilnet
