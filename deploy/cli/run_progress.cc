#include "deploy/cli/run_progress.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <utility>

namespace hilnet {

bool stdout_is_terminal() { return ::isatty(STDOUT_FILENO) == 1; }

std::string progress_text(const nlohmann::json& p, const Scenario& s) {
  auto number = [&](const char* key) { return p.contains(key) && p[key].is_number() ? p[key].get<double>() : 0.0; };
  const double samples = number("samples"), counted = number("samples_counted"), misses = number("deadline_misses");
  const auto active = static_cast<uint32_t>(number("active_controller_id"));
  std::string controller = active == 0 ? "no command yet" : "controller id " + std::to_string(active);
  for (const auto& c : s.controllers) {
    if (c.settings.controller_id == active) controller = c.name;
  }
  char line[256];
  std::snprintf(line, sizeof line, "t %.3f/%.3f s  %.0f samples  latency p50 %.1f us p99 %.1f us  misses %.0f (%.2f %%)  %s",
                number("t_s"), number("duration_s"), samples, number("latency_p50_us"), number("latency_p99_us"), misses,
                counted > 0 ? 100.0 * misses / counted : 0.0, controller.c_str());
  return line;
}

ProgressLine::ProgressLine(const Scenario& s, std::string progress_path)
    : scenario_(s), path_(std::move(progress_path)), next_draw_(std::chrono::steady_clock::now()) {
  std::remove(path_.c_str());  // an old run's figures are not this run's
}

ProgressLine::~ProgressLine() {
  if (drawn_) {
    std::fputs("\r\033[K", stdout);  // the summary takes the line
    std::fflush(stdout);
  }
  std::remove(path_.c_str());
}

void ProgressLine::update() {
  const auto now = std::chrono::steady_clock::now();
  if (now < next_draw_) return;
  next_draw_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(kRedraw_s));
  std::ifstream in(path_);
  if (!in) return;
  const nlohmann::json p = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!p.is_object()) return;
  // \r and "erase to the end of the line": one line, redrawn in place.
  std::fprintf(stdout, "\r%s\033[K", progress_text(p, scenario_).c_str());
  std::fflush(stdout);
  drawn_ = true;
}

}  // namespace hilnet
