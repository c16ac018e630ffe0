// Wakes a loop thread when its reader gets data: a middleware's receive
// thread signals an eventfd, the loop thread takes the data itself. The wait
// is a ppoll, whose timeout is as punctual as a nanosleep (a Fast DDS timed
// wait wakes about 30 us later on this kind of machine, which a 200 us period
// cannot spare). Internal to transport/.
#pragma once

#include <cstdint>

namespace hilnet {

class DataSignal {
 public:
  DataSignal();
  ~DataSignal();
  DataSignal(const DataSignal&) = delete;
  DataSignal& operator=(const DataSignal&) = delete;

  // Any thread; real-time safe.
  void notify() noexcept;
  // Real-time safe: true when data arrived before the absolute CLOCK_MONOTONIC deadline.
  bool wait(int64_t deadline_ns) noexcept;

 private:
  int fd_;
};

}  // namespace hilnet
