#include "transport/data_signal.h"

#include "common/realtime_thread.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace hilnet {

DataSignal::DataSignal() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (fd_ < 0) throw std::runtime_error(std::string("eventfd failed: ") + std::strerror(errno));
}

DataSignal::~DataSignal() { ::close(fd_); }

void DataSignal::notify() noexcept {
  const uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(fd_, &one, sizeof(one));
}

bool DataSignal::wait(int64_t deadline_ns) noexcept {
  pollfd p{fd_, POLLIN, 0};
  const int64_t remaining = std::max<int64_t>(0, deadline_ns - monotonic_ns());
  timespec ts{static_cast<time_t>(remaining / 1000000000LL), static_cast<long>(remaining % 1000000000LL)};
  const int rc = ::ppoll(&p, 1, &ts, nullptr);
  if (rc <= 0) return false;
  uint64_t count = 0;
  [[maybe_unused]] const ssize_t n = ::read(fd_, &count, sizeof(count));  // clear; the caller takes the data
  return true;
}

}  // namespace hilnet
