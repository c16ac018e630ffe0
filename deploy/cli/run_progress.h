// hilnet run's progress line: while a real-time or lockstep run goes, one
// line on the terminal, redrawn about 4 times a second from the plant's
// progress file (plant_server --progress-file, written by its telemetry
// thread): emulated time, samples, the last second's latency p50/p99, the
// deadline misses so far and the controller whose commands the plant applies.
// Only when stdout is a terminal; a pipe or a file gets nothing extra.
#pragma once

#include "run/scenario.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <string>

namespace hilnet {

bool stdout_is_terminal();

// The line for one progress file's contents, e.g.
// "t 1.250/3.000 s  6250 samples  latency p50 57.1 us p99 182.0 us  misses 3 (0.05 %)  leadlag".
std::string progress_text(const nlohmann::json& progress, const Scenario& s);

class ProgressLine {
 public:
  static constexpr double kRedraw_s = 0.25;
  static constexpr std::size_t kMaxFile_bytes = 4096;  // the plant writes about 250

  ProgressLine(const Scenario& s, std::string progress_path);
  ~ProgressLine();  // clears the line and removes the file
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // Redraws if kRedraw_s has passed and the file says something; call often.
  void update();

 private:
  const Scenario& scenario_;
  const std::string path_;
  std::chrono::steady_clock::time_point next_draw_;
  bool drawn_ = false;
};

}  // namespace hilnet
