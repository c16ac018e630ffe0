// Child processes of a run: started with their output in a log file, waited for
// with a timeout, killed when asked. Not real-time safe.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace hilnet {

class ChildProcess {
 public:
  // How a child is tied to its parent. A service the run owns (a broker)
  // dies with its parent and keeps out of the terminal's process group, so a
  // Ctrl-C meant for the run does not stop it under the run's processes.
  enum class Tie { kPlain, kServiceOfParent };
  // argv[0] is looked up on PATH when it has no '/'; the child runs in
  // working_dir (empty: the parent's).
  ChildProcess(std::string name, const std::vector<std::string>& argv, const std::string& log_path,
               Tie tie = Tie::kPlain, const std::string& working_dir = "");
  ~ChildProcess();  // a child still running is killed: nothing outlives its run
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool running();                 // reaps the child when it has ended
  void signal(int sig);
  // Waits up to timeout_s; returns false if it is still running.
  bool wait(double timeout_s);
  int exit_code() const { return exit_code_; }   // -signal when killed by a signal
  const std::string& name() const { return name_; }
  const std::string& log_path() const { return log_path_; }
  pid_t pid() const { return pid_; }

 private:
  std::string name_;
  std::string log_path_;
  pid_t pid_ = -1;
  bool done_ = false;
  int exit_code_ = 0;
};

// Runs a program to its end with an argument vector (never a shell: nothing in
// argv is interpreted), stdout and stderr in log_path. Returns its exit code
// (-signal when killed); after timeout_s it is killed and -SIGKILL returned.
// It runs in working_dir (empty: the caller's).
int run_program(const std::vector<std::string>& argv, const std::string& log_path, double timeout_s,
                const std::string& working_dir = "");

// The last lines of a log file, for error messages.
std::string tail_of_file(const std::string& path, int lines);

}  // namespace hilnet
