#include "deploy/cli/process_runner.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <deque>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace hilnet {

ChildProcess::ChildProcess(std::string name, const std::vector<std::string>& argv, const std::string& log_path, Tie tie,
                           const std::string& working_dir)
    : name_(std::move(name)), log_path_(log_path) {
  const pid_t parent = ::getpid();
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot open " + log_path + ": " + std::strerror(errno));
  pid_ = ::fork();
  if (pid_ < 0) {
    ::close(fd);
    throw std::runtime_error("fork failed for " + name_);
  }
  if (pid_ == 0) {
    if (tie == Tie::kServiceOfParent) {
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(1);  // the parent died before prctl
    }
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    if (!working_dir.empty() && ::chdir(working_dir.c_str()) != 0) {
      std::fprintf(stderr, "cannot enter %s: %s\n", working_dir.c_str(), std::strerror(errno));
      ::_exit(127);
    }
    ::execvp(args[0], args.data());
    std::fprintf(stderr, "cannot execute %s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(fd);
}

ChildProcess::~ChildProcess() {
  if (!running()) return;
  signal(SIGTERM);
  if (!wait(2.0)) {
    signal(SIGKILL);
    wait(2.0);
  }
}

bool ChildProcess::running() {
  if (done_ || pid_ <= 0) return false;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == 0) return true;
  done_ = true;
  if (r == pid_) exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  return false;
}

void ChildProcess::signal(int sig) {
  if (!done_ && pid_ > 0) ::kill(pid_, sig);
}

bool ChildProcess::wait(double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  // A pidfd wakes the wait the moment the child ends: callers time what the
  // child did (a link cut by ip) from its return, so a polling wait's 10 ms
  // would show up as a fault that happened late.
  const int pidfd = done_ || pid_ <= 0 ? -1 : static_cast<int>(::syscall(SYS_pidfd_open, pid_, 0));
  while (running()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= until) break;
    const auto left_ms = std::chrono::duration_cast<std::chrono::milliseconds>(until - now).count() + 1;
    if (pidfd >= 0) {
      pollfd p{pidfd, POLLIN, 0};
      ::poll(&p, 1, static_cast<int>(std::min<long long>(left_ms, 1000)));
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(std::min<long long>(left_ms, 10)));
    }
  }
  if (pidfd >= 0) ::close(pidfd);
  return !running();
}

int run_program(const std::vector<std::string>& argv, const std::string& log_path, double timeout_s,
                const std::string& working_dir) {
  ChildProcess p(argv.front(), argv, log_path, ChildProcess::Tie::kPlain, working_dir);
  if (!p.wait(timeout_s)) {
    p.signal(SIGKILL);
    p.wait(2.0);
    return -SIGKILL;
  }
  return p.exit_code();
}

std::string tail_of_file(const std::string& path, int lines) {
  std::ifstream in(path);
  std::deque<std::string> last;
  std::string line;
  while (std::getline(in, line)) {
    last.push_back(line);
    if (static_cast<int>(last.size()) > lines) last.pop_front();
  }
  std::string out;
  for (const auto& l : last) out += "  | " + l + "\n";
  return out;
}

}  // namespace hilnet
