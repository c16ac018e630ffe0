#include "deploy/cli/run_command.h"

#include "common/realtime_thread.h"
#include "deploy/cli/host_placement.h"
#include "deploy/cli/iceoryx_broker.h"
#include "deploy/cli/key_figures.h"
#include "deploy/cli/private_run_dir.h"
#include "deploy/cli/scope_command.h"
#include "deploy/cli/process_runner.h"
#include "deploy/cli/run_progress.h"
#include "deploy/cli/run_report.h"
#include "deploy/cli/stall_detector.h"
#include "deploy/cli/thread_table.h"
#include "run/inprocess_run.h"
#include "run/run_config.h"
#include "run/scenario.h"
#include "transport/dds_options.h"
#include "transport/governance.h"
#include "transport/security_files.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

namespace hilnet {

namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_interrupted{false};
void on_signal(int) { g_interrupted.store(true); }

std::set<std::string> shm_files() {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) names.insert(e.path().filename().string());
  return names;
}

// One domain per run, so runs in parallel (ctest -j, sweeps) never hear each other.
constexpr int kFirstPickedDomain = 1, kLastPickedDomain = 200;
int pick_domain() { return kFirstPickedDomain + static_cast<int>(::getpid() % (kLastPickedDomain - kFirstPickedDomain + 1)); }

// hilnet's kind for what a governance gives a periodic topic, if it is one.
std::optional<SecuritySettings::Protection> protection_kind_of(const TopicProtection& p) {
  using Protection = SecuritySettings::Protection;
  const std::string origin = "SIGN_WITH_ORIGIN_AUTHENTICATION";
  if (p == TopicProtection{"NONE", "NONE", "NONE"}) return Protection::kNone;
  if (p == TopicProtection{"NONE", origin, "NONE"}) return Protection::kOrigin;
  if (p == TopicProtection{origin, "NONE", "NONE"}) return Protection::kRtpsOrigin;
  if (p == TopicProtection{"NONE", "NONE", "SIGN"}) return Protection::kSign;
  if (p == TopicProtection{"NONE", "NONE", "ENCRYPT"}) return Protection::kEncrypt;
  return std::nullopt;
}

// What dir's governance gives the run's measurements and commands on every
// domain the run may use (its own, or any a run picks), as one of hilnet's
// kinds; a ConfigError naming the document otherwise.
SecuritySettings::Protection governed_periodic_protection(const Scenario& s, const std::string& dir) {
  const std::string file = dir + "/governance.p7s";
  const Governance governance(verified_governance(dir), file);
  std::optional<TopicProtection> found;
  std::string first;
  const int first_domain = s.dds_domain >= 0 ? s.dds_domain : kFirstPickedDomain;
  const int last_domain = s.dds_domain >= 0 ? s.dds_domain : kLastPickedDomain;
  for (int domain = first_domain; domain <= last_domain; ++domain) {
    for (const TopicKind kind : {TopicKind::kMeasurement, TopicKind::kCommand}) {
      const std::string topic = topic_name(s.instance, kind), where = topic + " on domain " + std::to_string(domain);
      const std::optional<TopicProtection> p = governance.protection(domain, topic);
      if (!p) throw ConfigError(file + ": no rule covers " + where + ": the vendor would deny it");
      if (!found) {
        found = p;
        first = where;
      } else if (*p != *found) {
        throw ConfigError(file + ": protects " + where + " otherwise than " + first + " (set dds.domain_id to run on one of them)");
      }
    }
  }
  const std::optional<SecuritySettings::Protection> kind = protection_kind_of(*found);
  if (!kind) {
    throw ConfigError(file + ": " + first + " has rtps " + found->rtps + ", metadata " + found->metadata + ", data " + found->data +
                      " protection: none of hilnet's kinds (deploy/security/make_ca.sh --periodic none|origin|rtps_origin|sign|encrypt)");
  }
  return *kind;
}

double read_t0_s(const std::string& path) {
  std::ifstream in(path);
  if (!in) return -1.0;
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("t0_monotonic_ns")) return -1.0;
  return static_cast<double>(j["t0_monotonic_ns"].get<int64_t>()) * 1e-9;
}

// security: on without security.dir — a fresh CA for the run and an identity
// per role: the plant, each controller (one not authorised gets none), an
// operator and a monitor (docs/security.md).
std::string make_security_artefacts(const Scenario& s, const std::string& dir) {
  const std::string scripts = source_dir() + "/deploy/security/";
  // A previous run's CA and keys, in this private run directory: its own,
  // replaced (the scripts never write into a key that exists).
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string log = dir + "/make.log";
  auto script = [&](const std::string& name, const std::vector<std::string>& args) {
    std::vector<std::string> argv{"bash", scripts + name};
    argv.insert(argv.end(), args.begin(), args.end());
    if (run_program(argv, log, 60.0) != 0) throw std::runtime_error("security: " + name + " failed:\n" + tail_of_file(log, 4));
  };
  script("make_ca.sh", {dir, "--periodic", protection_name(s.security.periodic)});
  auto identity = [&](const std::string& name, const char* role) {
    script("make_identity.sh", {dir, name, role, "--instance", s.instance});
  };
  identity("plant", "plant");
  identity("operator", "operator");
  identity("monitor", "monitor");
  for (const auto& c : s.controllers) identity(c.name, c.authorised ? "controller" : "none");
  return dir;
}

void fail_with_log(const ChildProcess& p, const std::string& what) {
  throw std::runtime_error(p.name() + " " + what + "; last lines of " + p.log_path() + ":\n" +
                           tail_of_file(p.log_path(), 8));
}

}  // namespace

SecuritySettings::Protection verify_security_dir(const Scenario& s, const std::string& dir) {
  SecuritySettings::Protection governed;
  try {
    verify_security_files(dir, "plant");
    for (const auto& c : s.controllers) verify_security_files(dir, c.name);
    governed = governed_periodic_protection(s, dir);
  } catch (const ConfigError& e) {
    throw ConfigError(s.file + ": security.dir: " + e.what());
  } catch (const std::runtime_error& e) {
    throw ConfigError(s.file + ": " + e.what());
  }
  if (s.security.periodic_named && governed != s.security.periodic) {
    throw ConfigError(s.file + ": security.protection.periodic: " + protection_name(s.security.periodic) + ", but " + dir +
                      "/governance.p7s protects the measurements and commands with " + protection_name(governed) +
                      " (its CA was made with make_ca.sh --periodic " + protection_name(governed) + ")");
  }
  return governed;
}

std::string binary_dir() {
  if (const char* env = std::getenv("HILNET_BIN_DIR"); env != nullptr && *env != '\0') return env;
  return fs::canonical("/proc/self/exe").parent_path().string();
}

nlohmann::json run_scenario(const RunOptions& options) {
  const Scenario s = load_scenario(options.scenario_path, options.overrides);  // fails before anything starts
  RunOptions o = options;
  ScopeOptions scope_at;
  if (!o.scope.empty()) {
    parse_listen_address(o.scope, scope_at);  // throws, naming the value
    if (s.mode == RunMode::kInprocess || !is_dds(s.transport)) {
      throw ConfigError(s.file + ": --scope watches a loop over DDS; this run is " +
                        (s.mode == RunMode::kInprocess ? "in process" : "on a CAN bus"));
    }
  }
  // A run that measures its loop transmission (a junction) reads samples.csv.
  if (o.outputs == RunOutputs::kSummary && s.plant == PlantType::kBearing && s.bearing.junction.enabled) {
    o.outputs = RunOutputs::kCsv;
  }
  // What the run makes is its user's alone: the run directory 0700, its
  // logs, keys and token 0600, and so for every process it starts.
  ::umask(077);
  const std::string out = take_private_run_dir(o.out_dir);
  const std::string config = out + "/run_config.json";
  nlohmann::json tree = s.tree;
  // What guards the periodic topics: the governance's word, which the
  // scenario's, where it names one, must match.
  SecuritySettings::Protection periodic = s.security.periodic;
  if (s.security.enabled) {
    const std::string dir = s.security.dir.empty() ? make_security_artefacts(s, out + "/security") : s.security.dir;
    periodic = verify_security_dir(s, dir);  // before any process starts
    tree["security"] = {{"enabled", true}, {"dir", dir}, {"protection", {{"periodic", protection_name(periodic)}}}};
    if (s.security.try_across_vendors) tree["security"]["try_across_vendors"] = true;
  }
  // The children check what they read against what was written here.
  const std::string config_text = tree.dump(2) + "\n";
  std::ofstream(config) << config_text;
  const std::string config_sha256 = sha256_hex(config_text);
  for (const char* stale : {"samples.csv", "plant_stats.json", "controller_stats.json", "plant_started.json", "summary.json"}) {
    fs::remove(out + "/" + stale);
  }
  RunContext ctx;
  if (s.security.enabled) ctx.periodic_protection = protection_name(periodic);
  if (s.mode == RunMode::kInprocess) {
    InprocessResult r = run_inprocess(s, out, o.outputs != RunOutputs::kSummary);
    const SamplesTable in_memory{std::move(r.samples.names), std::move(r.samples.columns)};
    nlohmann::json summary = write_run_report(s, out, ctx, o.outputs, o.outputs == RunOutputs::kSummary ? &in_memory : nullptr);
    if (!r.failure.empty()) throw std::runtime_error(r.failure + " (the plant went safe; " + out + "/summary.json)");
    return summary;
  }

  const std::set<std::string> shm_before = shm_files();
  ctx.dds_domain = s.dds_domain >= 0 ? s.dds_domain : pick_domain();
  const std::string domain = std::to_string(ctx.dds_domain);
  if (!o.quiet && s.transport == TransportKind::kSocketCan) {
    std::fprintf(stderr, "hilnet run: %s on %s (hilnet control list %s --scenario %s)\n", s.instance.c_str(),
                 s.can.interface.c_str(), s.instance.c_str(), o.scenario_path.c_str());
  } else if (!o.quiet) {
    const char* vendor = s.transport == TransportKind::kCycloneDds ? " --transport cyclonedds" : "";
    std::fprintf(stderr, "hilnet run: %s on DDS domain %s (hilnet control list %s --domain %s%s)\n", s.instance.c_str(),
                 domain.c_str(), s.instance.c_str(), domain.c_str(), vendor);
  }
  if (!o.quiet && s.security.enabled && uses_vendor(s, TransportKind::kFastDds) && periodic == SecuritySettings::Protection::kNone) {
    std::fprintf(stderr,
                 "hilnet run: warning: on Fast DDS the measurements and commands are access-controlled, not "
                 "authenticated: anyone who can send UDP to the plant can forge them (docs/security.md); "
                 "transport: cyclonedds authenticates them\n");
  }
  const std::string bin = binary_dir();
  std::string controller_failure;  // a controller that exited with an error of its own
  auto prev_int = std::signal(SIGINT, on_signal);
  auto prev_term = std::signal(SIGTERM, on_signal);
  {
    // Before any process it serves, and gone after them (declared first).
    const std::unique_ptr<IceoryxBroker> iceoryx =
        s.data_sharing && uses_vendor(s, TransportKind::kCycloneDds) ? std::make_unique<IceoryxBroker>(out + "/iox_roudi.log") : nullptr;
    const std::unique_ptr<ChildProcess> discovery_server = start_discovery_server(s, out);
    // The plant's telemetry thread writes what the line shows (not over a bus).
    std::unique_ptr<ProgressLine> progress =
        o.progress && is_dds(s.transport) ? std::make_unique<ProgressLine>(s, out + "/progress.json") : nullptr;
    // Real time over DDS on this machine: the canaries start before the plant
    // and watch until it ends (a CAN run's loops are in a guest of their own).
    std::unique_ptr<RunStallDetector> stall_detector =
        s.stall_detector && s.mode == RunMode::kRealtime && is_dds(s.transport) ? std::make_unique<RunStallDetector>(1.0 / s.sample_rate_hz, s.duration_s) : nullptr;
    std::vector<std::string> plant_argv{bin + "/plant_server", "--config", config, "--out", out, "--domain", domain};
    if (progress) plant_argv.insert(plant_argv.end(), {"--progress-file", out + "/progress.json"});
    plant_argv.insert(plant_argv.end(), {"--config-sha256", config_sha256});  // last: tests find the processes by the rest
    ChildProcess plant("plant_server", on_host(s, "plant", plant_argv, out), out + "/plant_server.log");
    // One process per controller; the first starts active, the others as
    // shadow or standby (extra_controllers).
    std::vector<std::unique_ptr<ChildProcess>> controllers;
    for (std::size_t i = 0; i < s.controllers.size(); ++i) {
      const std::string name = i == 0 ? "controller_client" : "controller_client_" + s.controllers[i].name;
      controllers.push_back(std::make_unique<ChildProcess>(
          name,
          on_host(s, s.controllers[i].name,
                  {bin + "/controller_client", "--config", config, "--out", out, "--domain", domain, "--slot",
                   std::to_string(i), "--config-sha256", config_sha256},
                  out),
          out + "/" + name + ".log"));
    }
    // The scope watches from the start; under security with the run's
    // operator identity, so that it may steer.
    std::unique_ptr<ChildProcess> scope;
    if (!o.scope.empty()) {
      // The token reaches the scope in a file only this user can read (not
      // on its command line, which every user can).
      // The token itself is never printed nor logged: where it is, is.
      const std::string token_file = out + "/scope_token";
      ::unlink(token_file.c_str());  // a previous run's
      write_new_scope_token(token_file);
      const std::string url = "http://" + scope_at.address + ":" + std::to_string(scope_at.port) + "/";
      std::fprintf(stderr, "hilnet run: scope at %s\n", how_to_steer(url, token_file).c_str());
      std::vector<std::string> argv{bin + "/hilnet", "scope", s.instance, "--domain", domain, "--listen", o.scope,
                                    "--transport", to_string(s.transport), "--token-file", token_file};
      if (s.security.enabled) {
        argv.insert(argv.end(), {"--security-dir", tree["security"]["dir"].get<std::string>(), "--identity", "operator"});
      }
      scope = std::make_unique<ChildProcess>("scope", argv, out + "/scope.log", ChildProcess::Tie::kServiceOfParent);
    }
    // The run's processes, whose loop each runs on its main thread.
    std::vector<WatchedProcess> processes{{"plant", plant.pid(), s.plant_thread}};
    for (std::size_t i = 0; i < controllers.size(); ++i) {
      processes.push_back({"controller " + s.controllers[i].name, controllers[i]->pid(), s.controller_thread});
    }
    if (stall_detector) {
      std::vector<WatchedThread> loops{{processes[0].name, plant.pid(), plant.pid(), {}, false}};
      for (std::size_t i = 0; i < controllers.size(); ++i) {
        if (s.controllers[i].role != ControllerRole::kActive) continue;
        loops.push_back({processes[i + 1].name, controllers[i]->pid(), controllers[i]->pid(), {}, false});
      }
      stall_detector->watch(std::move(loops));
    }
    ChildProcess& controller = *controllers.front();
    auto signal_all = [&](int sig) {
      plant.signal(sig);
      for (auto& c : controllers) c->signal(sig);
    };
    // Lockstep runs as fast as the transport allows; allow generously for it.
    const double budget_s = 40.0 + (s.mode == RunMode::kLockstep ? 20.0 * s.duration_s : 2.0 * s.duration_s);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(budget_s);
    bool killed = false, isolated = false;
    bool plant_started = false;
    double t0 = -1.0;  // the plant's first sample, CLOCK_MONOTONIC s: faults are timed from it
    while (plant.running()) {
      // A controller that fails before the plant starts (a misfit, a user law
      // that will not build) is the cause: say so now, not after the plant's
      // wait for it times out.
      const bool started_now = !plant_started && fs::exists(out + "/plant_started.json");
      plant_started = plant_started || started_now;
      // Read once the loops run: every process has applied its settings.
      if (started_now && s.mode == RunMode::kRealtime) ctx.threads = thread_table_json(processes);
      for (std::size_t i = 0; i < controllers.size() && !plant_started; ++i) {
        ChildProcess& c = *controllers[i];
        const bool refused = s.security.enabled && !s.controllers[i].authorised;  // exits 4, as it should
        if (!refused && !c.running() && c.exit_code() > 0) {
          signal_all(SIGTERM);
          plant.wait(5.0);
          fail_with_log(c, "exited with code " + std::to_string(c.exit_code()) + " before the plant started");
        }
      }
      if (g_interrupted.load()) {
        // Ctrl-C: stop every process cleanly; they still write what they have.
        signal_all(SIGTERM);
        if (!plant.wait(5.0)) fail_with_log(plant, "did not stop on SIGTERM");
        break;
      }
      if (std::chrono::steady_clock::now() > give_up) {
        signal_all(SIGTERM);
        plant.wait(5.0);
        throw std::runtime_error("run did not finish within " + std::to_string(budget_s) + " s");
      }
      const bool fault_pending = (s.kill_controller_at_s >= 0 && !killed) || (s.isolate_controller_at_s >= 0 && !isolated);
      if (fault_pending && t0 <= 0) t0 = read_t0_s(out + "/plant_started.json");  // written once, when the loop starts
      // Seconds since the plant's first sample (negative before it is known).
      const double t_s = t0 > 0 ? static_cast<double>(monotonic_ns()) * 1e-9 - t0 : -1.0;
      if (fault_pending && t0 > 0) {
        if (s.kill_controller_at_s >= 0 && !killed && t_s >= s.kill_controller_at_s) {
          controller.signal(SIGKILL);
          ctx.killed_controller_at_s = static_cast<double>(monotonic_ns()) * 1e-9 - t0;
          killed = true;
        }
        if (s.isolate_controller_at_s >= 0 && !isolated && t_s >= s.isolate_controller_at_s) {
          isolate_host(s, s.controllers.front().name, out);
          ctx.isolated_controller_at_s = static_cast<double>(monotonic_ns()) * 1e-9 - t0;
          isolated = true;
        }
      }
      if (progress) progress->update();
      // Every 20 ms, or until a pending fault's time when that comes first
      // (within 1 ms: takeover_after_fault allows 5): a tight poll costs the
      // loop a tenth of a vCPU in a VM under software emulation.
      double wait_s = 0.02;
      if (fault_pending && t0 > 0) {
        if (s.kill_controller_at_s >= 0 && !killed) wait_s = std::min(wait_s, s.kill_controller_at_s - t_s);
        if (s.isolate_controller_at_s >= 0 && !isolated) wait_s = std::min(wait_s, s.isolate_controller_at_s - t_s);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(std::max(wait_s, 0.0) * 1e6)));
    }
    progress.reset();  // the line is cleared before anything else is said
    if (stall_detector) {
      ctx.stalls = stall_detector->finish(out + "/plant_stats.json");
      if (!ctx.stalls.is_null()) std::ofstream(out + "/stalls.json") << ctx.stalls.dump(1) << "\n";
    }
    // 130: the plant was stopped by a signal and ended cleanly with a partial run.
    ctx.interrupted = plant.exit_code() == 130;
    if (plant.exit_code() != 0 && !ctx.interrupted) {
      fail_with_log(plant, "exited with code " + std::to_string(plant.exit_code()));
    }
    for (std::size_t i = 0; i < controllers.size(); ++i) {
      ChildProcess& c = *controllers[i];
      if (!c.wait(s.controller_idle_exit_s + 5.0)) {
        // Stopped (SIGSTOP), hung, or deaf to the plant's end: a dead peer like
        // a killed one. The plant ran on, safe and logged, so the run reports;
        // SIGKILL, because a stopped process holds a SIGTERM pending.
        c.signal(SIGKILL);
        c.wait(2.0);
        std::fprintf(stderr, "hilnet run: warning: %s did not exit after the plant finished; killed\n", c.name().c_str());
        ctx.controllers_lost.push_back({s.controllers[i].name, -SIGKILL});
        continue;
      }
      const bool refused = s.security.enabled && !s.controllers[i].authorised && c.exit_code() == 4;  // security did its job
      ctx.controllers_refused += refused ? 1 : 0;
      const bool faulted = (killed || isolated) && i == 0;  // the scenario's own fault
      if (!faulted && c.exit_code() != 0 && !refused) {
        // The emulated hardware outlives its controllers: the plant ran on
        // (safe, logged), so the run reports; the loss is in the summary.
        // Killed by a signal, the controller is a dead peer; exited with an
        // error of its own (a misfit, a bad parameter), the run has failed,
        // after its report.
        if (c.exit_code() > 0 && controller_failure.empty()) {
          controller_failure = c.name() + " exited with code " + std::to_string(c.exit_code()) + "; last lines of " +
                               c.log_path() + ":\n" + tail_of_file(c.log_path(), 8);
        }
        std::fprintf(stderr, "hilnet run: warning: %s exited with code %d during the run\n", c.name().c_str(), c.exit_code());
        ctx.controllers_lost.push_back({s.controllers[i].name, c.exit_code()});
      }
    }
  }
  std::signal(SIGINT, prev_int);
  std::signal(SIGTERM, prev_term);
  for (const auto& f : shm_files()) ctx.shm_leftovers += shm_before.count(f) == 0 ? 1 : 0;
  nlohmann::json summary = write_run_report(s, out, ctx, o.outputs);
  if (!controller_failure.empty()) throw std::runtime_error(controller_failure);
  return summary;
}

std::string human_summary(const nlohmann::json& j, const std::string& out_dir) {
  std::ostringstream os;
  os << j["scenario"].get<std::string>() << " (" << j["plant"].get<std::string>() << ", "
     << j["controller"].get<std::string>() << ", " << j["mode"].get<std::string>() << " over "
     << j["transport"].get<std::string>() << ", " << j["samples"].get<uint64_t>() << " samples at "
     << j["sample_rate_hz"].get<double>() << " Hz)\n";
  for (const KeyFigure& f : key_figures(j)) {
    os << "  " << f.label << std::string(f.label.size() < 16 ? 16 - f.label.size() : 1, ' ') << f.value << "\n";
  }
  const std::string outputs = j.value("outputs", "all");
  os << "  outputs         " << out_dir
     << (outputs == "summary" ? "/summary.json" : outputs == "csv" ? "/{summary.json,samples.csv}" : "/{summary.json,samples.csv,samples.mat,*.png}")
     << "\n";
  return os.str();
}

}  // namespace hilnet
