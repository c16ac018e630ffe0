// A controller plugin that does what a real-time loop must not, for the
// counterparts of the no-allocation test and the out-of-memory test. On every
// step it builds a std::vector (params.allocate: vector), or maps and unmaps a
// page with a direct system call (allocate: mmap), or, from grow_from_s of
// emulated time on, allocates and touches grow_bytes_per_step that it never
// frees (allocate: grow: a leak that a memory limit ends); with allocate:
// none it does none of these.
//
// Meanwhile it holds the bearing with a plain PD on the measurement (the
// gains of examples/custom_controller/bearing_pid.yaml without their
// integral, so a steady error remains), so that it can run as the owner.
#include "controller_client/user_law.h"

#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <vector>

namespace {

class AllocatingLaw final : public hilnet::UserLaw {
 public:
  AllocatingLaw(hilnet::ConfigNode params, const hilnet::UserLawContext& plant) : period_s_(1.0 / plant.sample_rate_hz) {
    if (plant.measurements.empty() || plant.measurements[0].unit != "m" || plant.commands.size() != 2) {
      throw hilnet::ConfigError(params.file() + ": allocating_law drives a bearing, not a " + plant.plant);
    }
    const std::string how = params.text("allocate", "none", {"none", "vector", "mmap", "grow"});
    grow_from_s_ = params.number("grow_from_s", 1.0, 0, 3600);
    grow_bytes_ = static_cast<std::size_t>(params.number("grow_bytes_per_step", 16 << 20, 4096, 1 << 30));
    params.finish();
    vector_ = how == "vector";
    mmap_ = how == "mmap";
    grow_ = how == "grow";
    bias_a_ = plant.commands[0].operating_value;
    limit_a_ = plant.commands[0].max_value - plant.commands[0].min_value;
  }

  void step(const hilnet::UserLawSample& s, std::span<double> commands) override {
    if (vector_) {
      std::vector<double> scratch(s.measurements.begin(), s.measurements.end());
      sink_ = sink_ + (scratch.empty() ? 0.0 : scratch.front());
    }
    if (mmap_) {
      const long page = ::syscall(SYS_mmap, nullptr, 4096, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (page != -1) ::syscall(SYS_munmap, page, 4096);
    }
    if (grow_ && s.t_s >= grow_from_s_) {
      leak_.emplace_back(new char[grow_bytes_]);
      std::memset(leak_.back().get(), 1, grow_bytes_);  // touched: resident, counted against the limit
    }
    const double y = s.measurements[0];
    derivative_a_ = (kTau_s * derivative_a_ + kKd * (y - y_prev_)) / (kTau_s + period_s_);
    y_prev_ = y;
    stepped_ = true;
    const double di = std::clamp(kKp * (s.reference[0] - y) - derivative_a_, -limit_a_, limit_a_);
    commands[0] = bias_a_ - di;
    commands[1] = bias_a_ + di;
  }

 private:
  static constexpr double kKp = 8891, kKd = 23.7, kTau_s = 274e-6;  // A/m, A s/m, s
  double period_s_, bias_a_ = 0, limit_a_ = 0, grow_from_s_ = 1.0;
  double derivative_a_ = 0, y_prev_ = 0;
  bool stepped_ = false, vector_ = false, mmap_ = false, grow_ = false;
  std::size_t grow_bytes_ = 0;
  std::vector<std::unique_ptr<char[]>> leak_;
  volatile double sink_ = 0.0;  // keeps the vector from being optimised away
};

}  // namespace

HILNET_CONTROLLER_PLUGIN(AllocatingLaw)
