#include "common/thread_sched_sampler.h"

#include "common/realtime_thread.h"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

namespace hilnet {

namespace {

// The stat file costs the watched threads more than schedstat (it takes the
// task's locks); threads seldom change CPU, so it is read every tenth pass.
constexpr uint64_t kCpuEveryPasses = 10;

// The task's two files, kept open: a pread from 0 reads them anew.
struct TaskFiles {
  int schedstat = -1;
  int stat = -1;
  TaskFiles(int pid, int tid) {
    const std::string dir = "/proc/" + std::to_string(pid) + "/task/" + std::to_string(tid);
    schedstat = ::open((dir + "/schedstat").c_str(), O_RDONLY | O_CLOEXEC);
    stat = ::open((dir + "/stat").c_str(), O_RDONLY | O_CLOEXEC);
  }
  ~TaskFiles() {
    if (schedstat >= 0) ::close(schedstat);
    if (stat >= 0) ::close(stat);
  }
  TaskFiles(const TaskFiles&) = delete;
  TaskFiles& operator=(const TaskFiles&) = delete;
};

// schedstat: "run_ns delay_ns timeslices"; stat (when with_cpu): field 39 is
// the CPU it last ran on, counted after the ')' that closes the command name
// (which may hold spaces and parentheses of its own); else cpu stays -1.
bool read_files(const TaskFiles& f, bool with_cpu, SchedSample& out) {
  char buf[1024];
  ssize_t n = f.schedstat < 0 ? -1 : ::pread(f.schedstat, buf, sizeof(buf) - 1, 0);
  if (n <= 0) return false;
  buf[n] = '\0';
  long long run_ns = 0, delay_ns = 0;
  if (std::sscanf(buf, "%lld %lld", &run_ns, &delay_ns) != 2) return false;
  out.t_ns = monotonic_ns();
  out.run_delay_ns = delay_ns;
  out.run_ns = run_ns;
  out.cpu = -1;
  if (!with_cpu) return true;
  n = f.stat < 0 ? -1 : ::pread(f.stat, buf, sizeof(buf) - 1, 0);
  if (n <= 0) return false;
  buf[n] = '\0';
  const char* p = std::strrchr(buf, ')');
  if (p == nullptr) return true;
  int field = 2;  // the ')' ends field 2
  for (++p; *p != '\0'; ++p) {
    if (*p != ' ') continue;
    if (++field == 39) {
      out.cpu = std::atoi(p + 1);
      break;
    }
  }
  return true;
}

// "some avg10=... avg60=... avg300=... total=US" on the first line.
bool read_pressure(int fd, SchedSample& out) {
  char buf[256];
  const ssize_t n = fd < 0 ? -1 : ::pread(fd, buf, sizeof(buf) - 1, 0);
  if (n <= 0) return false;
  buf[n] = '\0';
  const char* total = std::strstr(buf, "total=");
  if (total == nullptr) return false;
  out.t_ns = monotonic_ns();
  out.run_delay_ns = std::atoll(total + 6) * 1000;
  return true;
}

}  // namespace

bool read_thread_sched(int pid, int tid, SchedSample& out) {
  const TaskFiles f(pid, tid);
  return read_files(f, true, out);
}

ThreadSchedSampler::ThreadSchedSampler(std::vector<WatchedThread> threads, int64_t period_ns, int fifo_priority,
                                       double expected_s)
    : threads_(std::move(threads)), period_ns_(std::max<int64_t>(period_ns, 100'000)) {
  const auto passes = static_cast<std::size_t>(std::max(0.0, expected_s) * 1e9 / static_cast<double>(period_ns_)) + 1024;
  for (WatchedThread& w : threads_) w.samples.reserve(passes);
  pressure_.reserve(passes);
  thread_ = std::thread([this, fifo_priority] { run(fifo_priority); });
}

ThreadSchedSampler::~ThreadSchedSampler() { stop(); }

void ThreadSchedSampler::stop() {
  if (stopped_) return;
  stopped_ = true;
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

void ThreadSchedSampler::run(int fifo_priority) noexcept {
  if (fifo_priority > 0) {
    sched_param p{};
    p.sched_priority = fifo_priority;
    realtime_.store(pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0);
  }
  std::vector<std::unique_ptr<TaskFiles>> files;
  for (const WatchedThread& w : threads_) files.push_back(std::make_unique<TaskFiles>(w.pid, w.tid));
  const int pressure_fd = ::open("/proc/pressure/cpu", O_RDONLY | O_CLOEXEC);  // absent without PSI
  int64_t due = monotonic_ns();
  for (uint64_t pass = 0; !stop_.load(std::memory_order_relaxed); ++pass) {
    const bool with_cpu = pass % kCpuEveryPasses == 0;
    for (std::size_t i = 0; i < threads_.size(); ++i) {
      WatchedThread& w = threads_[i];
      if (w.gone) continue;
      SchedSample s;
      if (read_files(*files[i], with_cpu, s)) w.samples.push_back(s);
      else w.gone = true;
    }
    if (SchedSample p; read_pressure(pressure_fd, p)) pressure_.push_back(p);
    due = std::max(due + period_ns_, monotonic_ns());
    sleep_until_ns(due);
  }
  if (pressure_fd >= 0) ::close(pressure_fd);
}

}  // namespace hilnet
