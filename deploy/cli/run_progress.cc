#include "deploy/cli/run_progress.h"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <utility>

namespace hilnet {

bool stdout_is_terminal() { return ::isatty(STDOUT_FILENO) == 1; }

std::string progress_text(const nlohmann::json& p, const Scenario& s) {
  // A number from the file, finite and within [0, 1e12] (anything else reads 0).
  auto number = [&](const char* key) {
    const double v = p.contains(key) && p[key].is_number() ? p[key].get<double>() : 0.0;
    return std::isfinite(v) && v >= 0.0 && v <= 1e12 ? v : 0.0;
  };
  const double samples = number("samples"), counted = number("samples_counted"), misses = number("deadline_misses");
  const double id = number("active_controller_id");
  const auto active = id <= 4294967295.0 ? static_cast<uint32_t>(id) : 0u;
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
  std::remove((path_ + ".tmp").c_str());  // the plant's, if it was stopped mid-write
}

void ProgressLine::update() {
  const auto now = std::chrono::steady_clock::now();
  if (now < next_draw_) return;
  next_draw_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(kRedraw_s));
  // The plant's small file, read without blocking (not a FIFO someone left
  // there), never through a link, never more than a few kilobytes.
  const int fd = ::open(path_.c_str(), O_RDONLY | O_NONBLOCK | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  struct stat st {};
  char text[kMaxFile_bytes];
  const ssize_t n = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) ? ::read(fd, text, sizeof text) : -1;
  ::close(fd);
  if (n <= 0) return;
  const nlohmann::json p = nlohmann::json::parse(text, text + n, nullptr, /*allow_exceptions=*/false);
  if (!p.is_object()) return;
  // \r and "erase to the end of the line": one line, redrawn in place, cut
  // to the terminal's width (a wrapped line would scroll at every redraw).
  std::string line = progress_text(p, scenario_);
  winsize ws{};
  if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 1 && line.size() >= ws.ws_col) line.resize(ws.ws_col - 1);
  std::fprintf(stdout, "\r%s\033[K", line.c_str());
  std::fflush(stdout);
  drawn_ = true;
}

}  // namespace hilnet
