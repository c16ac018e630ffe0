// The bare exchange under hilnet's loop, through the same Transport
// endpoints the loop uses: a Measurement out at every tick, a Command echo
// back, nothing else. Per DDS vendor and wake design, it is the floor the
// loop's latency and deadline misses are compared with (docs/performance.md).
//
//   transport_pingpong --transport fastdds|cyclonedds --wake wait|listener [--data-sharing]
//                      [--samples 15000] [--domain N] [--period-us 200] [--spin-us 50] [--rtt-out FILE]
//
// The ping side (a PlantEndpoint) forks the pong side (a ControllerEndpoint)
// and sends a Measurement at every tick, paced as the plant paces its samples
// (wait for echoes until spin-us before the tick, then spin to it), whether or
// not the last echo came back. wait: each side's thread wakes on the data and
// takes it. listener: the pong answers on its receive thread, and the ping
// side's receive thread stamps each echo as it arrives, as the plant's does.
// over_period_rate is the fraction of ticks whose echo did not come back
// within one period (or at all): the bare deadline-miss rate.
#include "common/percentile.h"
#include "common/realtime_thread.h"
#include "deploy/cli/iceoryx_broker.h"
#include "transport/cyclonedds/cyclonedds_transport.h"
#include "transport/fastdds/fastdds_transport.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

using namespace hilnet;

namespace {

constexpr uint64_t kWarmupSeq = 1ULL << 40;
constexpr int64_t kIdleExitNs = 3'000'000'000LL;

struct Args {
  std::string transport = "fastdds";
  std::string wake = "wait";
  int samples = 15000, domain = 150, period_us = 200, spin_us = 50;
  std::string rtt_out;  // one round trip per line, us (the distribution plot)
  bool pong = false;
  bool data_sharing = false;  // shared memory: Fast DDS's data-sharing, Cyclone over iceoryx (its broker started here)
  bool under_broker = false;  // the ping side, started by the process that owns the iceoryx broker
};

DdsOptions options(const Args& a) {
  DdsOptions o;
  o.domain_id = a.domain;
  o.instance = "pingpong";
  o.wake = a.wake == "listener" ? DdsWake::kListener : DdsWake::kWait;
  o.data_sharing = a.data_sharing;
  return o;
}

// Pong: answer every Measurement with a Command of the same seq.
class Echo final : public MeasurementHandler {
 public:
  explicit Echo(ControllerEndpoint& e) : endpoint_(e) {}
  void on_measurement(const Measurement& m) noexcept override {
    Command c;
    c.seq = m.seq;
    c.count = 2;
    endpoint_.publish_command(c);
    last_ns.store(monotonic_ns(), std::memory_order_relaxed);
  }
  std::atomic<int64_t> last_ns{monotonic_ns()};

 private:
  ControllerEndpoint& endpoint_;
};

int run_pong(const Args& a) {
  const DdsOptions o = options(a);
  auto endpoint = a.transport == "cyclonedds" ? cyclonedds::make_controller_endpoint(o) : fastdds::make_controller_endpoint(o);
  Echo echo(*endpoint);
  const bool on_receive_thread = endpoint->deliver_measurements_to(&echo);
  Measurement m;
  while (monotonic_ns() - echo.last_ns.load(std::memory_order_relaxed) < kIdleExitNs) {  // idle exit
    if (on_receive_thread) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    } else if (endpoint->wait_measurement(monotonic_ns() + 50'000'000)) {
      while (endpoint->take_measurement(m)) echo.on_measurement(m);
    }
  }
  endpoint->deliver_measurements_to(nullptr);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "transport_pingpong: %s needs a value\n", k.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (k == "--transport") a.transport = value();
    else if (k == "--wake") a.wake = value();
    else if (k == "--samples") a.samples = std::atoi(value().c_str());
    else if (k == "--domain") a.domain = std::atoi(value().c_str());
    else if (k == "--period-us") a.period_us = std::atoi(value().c_str());
    else if (k == "--spin-us") a.spin_us = std::atoi(value().c_str());
    else if (k == "--rtt-out") a.rtt_out = value();
    else if (k == "--pong") a.pong = true;
    else if (k == "--data-sharing") a.data_sharing = true;
    else if (k == "--under-broker") a.under_broker = true;
    else {
      std::fprintf(stderr, "transport_pingpong: unknown argument %s\n", k.c_str());
      return 2;
    }
  }
  if ((a.transport != "fastdds" && a.transport != "cyclonedds") || (a.wake != "wait" && a.wake != "listener") ||
      a.samples < 1 || a.samples > 10'000'000 || a.domain < 0 || a.domain > 232 || a.period_us < 10 ||
      a.spin_us < 0 || a.spin_us >= a.period_us) {
    std::fprintf(stderr, "transport_pingpong: --transport fastdds|cyclonedds, --wake wait|listener, "
                         "--samples 1..1e7, --domain 0..232, --period-us >= 10, 0 <= --spin-us < period\n");
    return 2;
  }
  if (a.pong) return run_pong(a);

  if (a.data_sharing && a.transport == "cyclonedds" && !a.under_broker) {
    // iox-roudi, stopping, signals every process still registered with it: the
    // broker's owner is this process, which is neither side (both end first).
    try {
      const IceoryxBroker iceoryx((a.rtt_out.empty() ? std::string("/tmp/transport_pingpong") : a.rtt_out) +
                                  ".iox_roudi.log");
      std::vector<char*> args(argv, argv + argc);
      args.push_back(const_cast<char*>("--under-broker"));
      args.push_back(nullptr);
      const pid_t ping = fork();
      if (ping == 0) {
        execv("/proc/self/exe", args.data());
        _exit(127);
      }
      int status = 0;
      waitpid(ping, &status, 0);
      return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "transport_pingpong: %s\n", e.what());
      return 2;
    }
  }
  const pid_t child = fork();
  if (child == 0) {
    const std::string d = std::to_string(a.domain);
    execl("/proc/self/exe", argv[0], "--pong", "--domain", d.c_str(), "--transport", a.transport.c_str(), "--wake",
          a.wake.c_str(), a.data_sharing ? "--data-sharing" : nullptr, nullptr);
    _exit(127);
  }
  const DdsOptions o = options(a);
  auto endpoint = a.transport == "cyclonedds" ? cyclonedds::make_plant_endpoint(o) : fastdds::make_plant_endpoint(o);
  endpoint->wait_for_controllers(1, 20.0);
  Measurement m;
  Command c;
  // Warm up until echoes come back both ways (matching is one-sided at
  // first), and a little longer: the first writes of a connection are slow.
  int echoes = 0;
  for (int i = 0; i < 20000 && echoes < 200; ++i) {
    m.seq = kWarmupSeq;
    endpoint->publish_measurement(m);
    endpoint->wait_command(monotonic_ns() + 1'000'000);
    while (endpoint->take_command(c)) echoes += c.seq == kWarmupSeq ? 1 : 0;
  }
  const int64_t period_ns = static_cast<int64_t>(a.period_us) * 1000, spin_ns = static_cast<int64_t>(a.spin_us) * 1000;
  const auto n = static_cast<std::size_t>(a.samples);
  std::vector<int64_t> sent(n, 0);
  std::vector<double> rtt_of(n, -1.0);
  auto take_echoes = [&] {
    while (endpoint->take_command(c)) {
      if (c.seq >= n) continue;
      const int64_t arrived = c.received_ns > 0 ? c.received_ns : monotonic_ns();
      if (rtt_of[c.seq] < 0) rtt_of[c.seq] = static_cast<double>(arrived - sent[c.seq]) * 1e-3;
    }
  };
  const int64_t start = monotonic_ns() + 1'000'000;
  for (std::size_t k = 0; k < n; ++k) {
    const int64_t due = start + static_cast<int64_t>(k) * period_ns;
    while (monotonic_ns() < due - spin_ns) {
      if (endpoint->wait_command(due - spin_ns)) take_echoes();
    }
    while (monotonic_ns() < due) take_echoes();
    m.seq = k;
    sent[k] = monotonic_ns();
    endpoint->publish_measurement(m);
  }
  const int64_t drain_until = monotonic_ns() + 50'000'000;
  while (monotonic_ns() < drain_until) {
    if (endpoint->wait_command(drain_until)) take_echoes();
  }
  endpoint.reset();
  int status = 0;
  waitpid(child, &status, 0);
  std::vector<double> rtt_us;
  int lost = 0, over_period = 0;
  for (double r : rtt_of) {
    if (r < 0) {
      ++lost;
      ++over_period;
      continue;
    }
    rtt_us.push_back(r);
    if (r > a.period_us) ++over_period;
  }
  std::sort(rtt_us.begin(), rtt_us.end());
  if (!a.rtt_out.empty()) {
    FILE* f = std::fopen(a.rtt_out.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "transport_pingpong: cannot write %s\n", a.rtt_out.c_str());
      return 2;
    }
    for (double r : rtt_us) std::fprintf(f, "%.1f\n", r);
    std::fclose(f);
  }
  auto pct = [&](double q) { return rtt_us.empty() ? 0.0 : rtt_us[nearest_rank_index(q, rtt_us.size())]; };
  std::printf("{\"transport\": \"%s\", \"wake\": \"%s\", \"data_sharing\": %s, \"period_us\": %d, \"samples\": %zu, \"lost\": %d, "
              "\"over_period_rate\": %.5f, \"rtt_us\": {\"p50\": %.1f, \"p90\": %.1f, \"p99\": %.1f, \"p999\": %.1f, "
              "\"max\": %.1f}}\n",
              a.transport.c_str(), a.wake.c_str(), a.data_sharing ? "true" : "false", a.period_us, rtt_us.size(), lost,
              static_cast<double>(over_period) / static_cast<double>(n), pct(0.5), pct(0.9), pct(0.99), pct(0.999),
              rtt_us.empty() ? 0.0 : rtt_us.back());
  return lost == a.samples ? 1 : 0;
}
