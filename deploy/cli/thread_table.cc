#include "deploy/cli/thread_table.h"

#include "common/thread_sched_sampler.h"

#include <sched.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hilnet {

namespace fs = std::filesystem;

namespace {

std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

long vm_locked_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmLck:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

const char* policy_name(int policy) {
  switch (policy) {
    case SCHED_OTHER: return "SCHED_OTHER";
    case SCHED_FIFO: return "SCHED_FIFO";
    case SCHED_RR: return "SCHED_RR";
    case SCHED_BATCH: return "SCHED_BATCH";
    case SCHED_IDLE: return "SCHED_IDLE";
    default: return "?";
  }
}

}  // namespace

nlohmann::json thread_table_json(const std::vector<WatchedProcess>& processes) {
  nlohmann::json table = nlohmann::json::array();
  for (const WatchedProcess& p : processes) {
    const std::string task_dir = "/proc/" + std::to_string(p.pid) + "/task";
    std::error_code ec;
    std::vector<pid_t> tids;
    for (const auto& e : fs::directory_iterator(task_dir, ec)) tids.push_back(std::stoi(e.path().filename().string()));
    std::sort(tids.begin(), tids.end());
    nlohmann::json threads = nlohmann::json::array();
    for (pid_t tid : tids) {
      const int policy = ::sched_getscheduler(tid);
      sched_param param{};
      ::sched_getparam(tid, &param);
      SchedSample where;
      read_thread_sched(p.pid, tid, where);
      const bool loop = tid == p.pid;
      nlohmann::json t = {{"tid", tid},
                          {"role", loop ? "loop" : "middleware or helper"},
                          {"policy", policy_name(policy)},
                          {"priority", param.sched_priority},
                          {"cpu", where.cpu}};
      if (loop) {
        // Granted: what the scenario asked for is what the thread has.
        const bool fifo_ok = p.asked.fifo_priority == 0 ? policy == SCHED_OTHER
                                                         : policy == SCHED_FIFO && param.sched_priority == p.asked.fifo_priority;
        t["asked"] = p.asked.fifo_priority == 0 ? "SCHED_OTHER" : "SCHED_FIFO " + std::to_string(p.asked.fifo_priority);
        t["granted"] = fifo_ok;
      } else {
        t["waits_in"] = first_line(task_dir + "/" + std::to_string(tid) + "/wchan");
      }
      threads.push_back(t);
    }
    table.push_back({{"process", p.name}, {"pid", p.pid}, {"vm_locked_kb", vm_locked_kb(p.pid)},
                     {"memory_lock_asked", p.asked.lock_memory}, {"threads", threads}});
  }
  return table;
}

}  // namespace hilnet
