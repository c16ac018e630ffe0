// A controller plugin that does what a real-time loop must not, for the
// counterparts of the no-allocation test: on every step it builds a
// std::vector (params.allocate: vector) or maps and unmaps a page with a
// direct system call (allocate: mmap); with allocate: none it does neither.
// It commands the plant's operating point: it runs as a shadow.
#include "controller_client/user_law.h"

#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <vector>

namespace {

class AllocatingLaw final : public hilnet::UserLaw {
 public:
  AllocatingLaw(hilnet::ConfigNode params, const hilnet::UserLawContext& plant) {
    const std::string how = params.text("allocate", "none", {"none", "vector", "mmap"});
    params.finish();
    vector_ = how == "vector";
    mmap_ = how == "mmap";
    for (const auto& c : plant.commands) operating_.push_back(c.operating_value);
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
    for (std::size_t i = 0; i < commands.size() && i < operating_.size(); ++i) commands[i] = operating_[i];
  }

 private:
  bool vector_ = false, mmap_ = false;
  std::vector<double> operating_;
  volatile double sink_ = 0.0;  // keeps the vector from being optimised away
};

}  // namespace

HILNET_CONTROLLER_PLUGIN(AllocatingLaw)
