#include "deploy/cli/iceoryx_broker.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace fs = std::filesystem;

namespace hilnet {

namespace {

constexpr const char* kLockFile = "/tmp/hilnet-iceoryx.lock";
constexpr double kStartTimeout_s = 10.0;

bool log_says_ready(const std::string& log) {
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return text.str().find("RouDi is ready for clients") != std::string::npos;
}

// A client of iceoryx that died without deregistering (a SIGKILLed
// controller) leaves its socket and lock, /tmp/iceoryx_rt_<pid>_<n>[.lock].
// Under the machine-wide lock every such entry of a dead process is a leftover.
void remove_dead_clients_entries() {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("/tmp", ec)) {
    const std::string name = entry.path().filename().string();
    constexpr const char* kPrefix = "iceoryx_rt_";
    if (name.rfind(kPrefix, 0) != 0) continue;
    const std::string pid = name.substr(std::strlen(kPrefix), name.find('_', std::strlen(kPrefix)) - std::strlen(kPrefix));
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (fs::exists("/proc/" + pid, ec)) continue;
    struct stat st {};
    if (::lstat(entry.path().c_str(), &st) != 0 || st.st_uid != ::geteuid()) continue;  // only our own
    fs::remove(entry.path(), ec);
  }
}

}  // namespace

IceoryxBroker::IceoryxBroker(const std::string& log, double wait_for_lock_s) {
  // flock needs only a read-only descriptor: any user may take the lock.
  lock_fd_ = ::open(kLockFile, O_RDONLY | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (lock_fd_ < 0) lock_fd_ = ::open(kLockFile, O_RDONLY | O_CLOEXEC | O_NOFOLLOW);  // another user's
  if (lock_fd_ < 0) throw std::runtime_error(std::string("cannot open ") + kLockFile + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(lock_fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(lock_fd_);
    throw std::runtime_error(std::string(kLockFile) + " is not a regular file");
  }
  try {
    start(log, wait_for_lock_s);
  } catch (...) {
    roudi_.reset();
    ::close(lock_fd_);
    throw;
  }
}

void IceoryxBroker::start(const std::string& log, double wait_for_lock_s) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_for_lock_s);
  bool said = false;
  while (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    if (std::chrono::steady_clock::now() > give_up) {
      throw std::runtime_error(std::string("another run's iceoryx broker still runs after ") +
                               std::to_string(static_cast<int>(wait_for_lock_s)) + " s (" + kLockFile + ")");
    }
    if (!said) std::fprintf(stderr, "hilnet: waiting for another run's iceoryx broker to end (%s)\n", kLockFile);
    said = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  remove_dead_clients_entries();
  roudi_ = std::make_unique<ChildProcess>("iox-roudi", std::vector<std::string>{"iox-roudi", "--log-level", "warning"},
                                          log, ChildProcess::Tie::kServiceOfParent);
  const auto started_by = std::chrono::steady_clock::now() + std::chrono::duration<double>(kStartTimeout_s);
  while (!log_says_ready(log)) {
    if (!roudi_->running() || std::chrono::steady_clock::now() > started_by) {
      throw std::runtime_error("the iceoryx broker iox-roudi (Debian package iceoryx) did not start; is another "
                               "iox-roudi running on this machine? " + log + ": " + tail_of_file(log, 2));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

IceoryxBroker::~IceoryxBroker() {
  // Its clients have ended: it removes its /dev/shm entries and exits at once.
  // Killed instead, it leaves them; the next broker reclaims them.
  roudi_->signal(SIGTERM);
  roudi_->wait(10.0);
  roudi_.reset();
  remove_dead_clients_entries();
  ::close(lock_fd_);
}

}  // namespace hilnet
