// The plant's own view of its loop for a scope (hilnet scope) and an
// operator (hilnet control): about 25 messages a second, from a thread beside
// the loop, never on it. Each carries every few samples since the last
// message, the last second's latency distribution and the misses so far, all
// read from the session's log, so the scope sees what summary.json will say.
#pragma once

#include "plant_server/plant_session.h"
#include "transport/transport.h"

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

namespace hilnet {

class TelemetryPublisher {
 public:
  static constexpr double kInterval_s = 0.04;
  // Rows younger than this may still get their answer written by the loop.
  static constexpr double kSettle_s = 0.02;

  // How often the progress file is rewritten: a terminal's line needs no more.
  static constexpr int kMessagesPerProgress = 6;

  // Not real-time safe. Starts the thread; the session, descriptor and
  // endpoint must outlive this object. With a progress path, the same figures
  // also go to that file about 4 times a second (replaced whole, by rename),
  // for hilnet run's progress line.
  TelemetryPublisher(const PlantSession& session, const PlantDescriptor& descriptor, PlantEndpoint& endpoint,
                     std::string progress_path = "");
  ~TelemetryPublisher();  // stops and joins
  TelemetryPublisher(const TelemetryPublisher&) = delete;
  TelemetryPublisher& operator=(const TelemetryPublisher&) = delete;

  // After the loop: stops the thread and sends the last rows and the end.
  void finish();

 private:
  void run();
  void stop();
  // One message covering what the log holds (on the thread, or after it).
  void publish(bool finished);
  void write_progress() const;

  const PlantSession& session_;
  const PlantDescriptor& descriptor_;
  PlantEndpoint& endpoint_;
  const std::string progress_path_;
  int messages_since_progress_ = 0;
  const int64_t period_ns_;
  uint64_t next_row_ = 0;                // the first row not yet read
  uint64_t misses_ = 0;                  // over rows read
  uint64_t counted_ = 0;                 // rows read (a ring log may skip some)
  std::vector<int64_t> last_second_ns_;  // latencies of the last second's rows read, a ring
  std::size_t ring_next_ = 0, ring_filled_ = 0;
  std::vector<int64_t> scratch_;
  Telemetry message_;
  std::atomic<bool> stop_{false};
  std::thread thread_;                   // last: it starts once the rest is built
};

}  // namespace hilnet
