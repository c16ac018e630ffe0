#include "run/scenario.h"

#include "run/plant_registry.h"

#include "common/yaml_json.h"
#include "controller_client/controller_config.h"
#include "plant_server/bearing_config.h"
#include "plant_server/stage_config.h"
#include "plant_server/stepper_config.h"
#include "transport/cyclonedds/cyclonedds_transport.h"
#include "transport/fastdds/dds_profile.h"
#include "transport/socketcan/can_frame_layout.h"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hilnet {

namespace fs = std::filesystem;

std::string source_dir() {
  if (const char* env = std::getenv("HILNET_SOURCE_DIR"); env != nullptr && *env != '\0') return env;
  return HILNET_SOURCE_DIR;
}

namespace {

template <typename E>
struct Named {
  E value;
  const char* name;
};
constexpr Named<RunMode> kRunModes[] = {
    {RunMode::kRealtime, "realtime"}, {RunMode::kLockstep, "lockstep"}, {RunMode::kInprocess, "inprocess"}};
constexpr Named<TransportKind> kTransports[] = {
    {TransportKind::kFastDds, "fastdds"}, {TransportKind::kCycloneDds, "cyclonedds"}, {TransportKind::kSocketCan, "socketcan"}};
constexpr Named<DdsWake> kDdsWakes[] = {{DdsWake::kWait, "wait"}, {DdsWake::kListener, "listener"}};

template <typename E, std::size_t N>
std::vector<std::string> names_of(const Named<E> (&table)[N]) {
  std::vector<std::string> names;
  for (const auto& n : table) names.emplace_back(n.name);
  return names;
}
// `name` is one of the table's (the reader checked it against names_of).
template <typename E, std::size_t N>
E read_enum(const std::string& name, const Named<E> (&table)[N]) {
  for (const auto& n : table) {
    if (name == n.name) return n.value;
  }
  return table[0].value;
}
template <typename E, std::size_t N>
const char* name_in(E value, const Named<E> (&table)[N]) {
  for (const auto& n : table) {
    if (value == n.value) return n.name;
  }
  return "?";
}

// A controller's own transport: the scenario's unless it names the other DDS
// vendor (a CAN run's controllers are on the bus).
TransportKind controller_transport(ConfigNode& n, const Scenario& s) {
  const TransportKind t = read_enum(n.text("transport", to_string(s.transport), names_of(kTransports)), kTransports);
  if (is_dds(t) != is_dds(s.transport)) {
    n.fail("transport", std::string(to_string(t)) + " beside a plant on " + to_string(s.transport) +
                            " (a controller may use either DDS vendor; the bus carries only the bus)");
  }
  return t;
}

std::string resolve_controller_file(const std::string& name, const std::string& scenario_path) {
  const fs::path as_given(name);
  std::vector<fs::path> candidates;
  if (as_given.is_absolute()) {
    candidates.push_back(as_given);
  } else {
    candidates.push_back(fs::path(scenario_path).parent_path() / as_given);
    candidates.push_back(fs::path(source_dir()) / "deploy" / "controllers" / as_given);
    candidates.push_back(fs::path(source_dir()) / "deploy" / "controllers" / (name + ".yaml"));
  }
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c)) return fs::weakly_canonical(c).string();
  }
  throw ConfigError(scenario_path + ": controller: no controller file '" + name +
                    "' (looked beside the scenario and in deploy/controllers/)");
}

// The list at key; nullptr when absent, and anything but a list fails.
const nlohmann::json* optional_list(ConfigNode& top, const char* key) {
  const nlohmann::json* list = top.raw(key);
  if (list == nullptr || list->is_null()) return nullptr;
  if (!list->is_array()) top.fail(key, "expected a list");
  return list;
}

// A scheduled request's sample, from its at_s.
uint64_t sample_at(ConfigNode& n, const Scenario& s) {
  return static_cast<uint64_t>(std::llround(n.required_number("at_s", 0, s.duration_s) * s.sample_rate_hz));
}

// The scenario's controller of that name, failing at key when there is none.
const ControllerSlot& named_controller(ConfigNode& n, const Scenario& s, const std::string& key, const std::string& name) {
  const auto slot = std::find_if(s.controllers.begin(), s.controllers.end(), [&](const auto& c) { return c.name == name; });
  if (slot == s.controllers.end()) n.fail(key, "no controller named '" + name + "' in this scenario");
  return *slot;
}

// extra_controllers: [{controller, name, role: shadow | standby, strength, id, bumpless}];
// load_scenario has put each controller file's tree under controller_params.
void parse_extra_controllers(ConfigNode& top, Scenario& s) {
  const nlohmann::json* list = optional_list(top, "extra_controllers");
  if (list == nullptr) return;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const std::string path = "extra_controllers[" + std::to_string(i) + "]";
    ConfigNode n(&(*list)[i], s.file, path);
    ControllerSlot slot;
    n.required_text("controller");
    const std::string file = n.text("controller_file", s.file);
    if (!n.has("controller_params")) n.fail("controller_params", "missing (load the scenario with hilnet)");
    slot.params = (*list)[i]["controller_params"];
    parse_controller_params(ConfigNode(&slot.params, file, path + ".controller_params"), slot.settings);
    n.skip("controller_params");
    slot.settings.reference = s.controller().reference;
    slot.settings.controller_id = static_cast<uint32_t>(n.integer("id", static_cast<long long>(i) + 2, 1, 1 << 30));
    slot.name = n.name("name", slot.settings.name);
    slot.role = parse_role(n.text("role", "standby", {"shadow", "standby", "active"}));
    slot.authorised = n.boolean("authorised", true);
    slot.strength = static_cast<uint32_t>(n.integer("strength", 5, 1, 1 << 30));
    slot.bumpless = n.boolean("bumpless", true);
    slot.transport = controller_transport(n, s);
    n.finish();
    if (std::fabs(slot.settings.sample_rate_hz - s.sample_rate_hz) > 1e-9 * s.sample_rate_hz) {
      throw ConfigError(file + ": sample_rate_hz: controller designed for " + std::to_string(slot.settings.sample_rate_hz) +
                        " Hz, scenario samples at " + std::to_string(s.sample_rate_hz) + " Hz");
    }
    for (const auto& other : s.controllers) {
      if (other.name == slot.name) n.fail("name", "'" + slot.name + "' is taken by another controller (give it a name)");
      if (other.settings.controller_id == slot.settings.controller_id) {
        n.fail("id", std::to_string(slot.settings.controller_id) + " is taken by controller '" + other.name + "'");
      }
    }
    s.controllers.push_back(slot);
  }
}

// redundancy: none | hot_standby. A hot standby is a second process of the
// first controller's law, on another CPU (the first pinned to the first CPU
// this process may use, or where realtime.controller_thread.cpu pins it, the
// standby to the next):
// it publishes all along at a lower strength, so the plant takes it when the
// owner has been silent for safety.failover_after_samples, a stall of the
// owner's CPU included, and hands back when the owner answers again.
void add_hot_standby(ConfigNode& top, Scenario& s) {
  if (top.text("redundancy", "none", {"none", "hot_standby"}) != "hot_standby") return;
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  std::vector<int> cpus;
  if (::sched_getaffinity(0, sizeof(allowed), &allowed) == 0) {
    for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
      if (CPU_ISSET(cpu, &allowed)) cpus.push_back(cpu);
    }
  }
  if (cpus.size() < 2) top.fail("redundancy", "hot_standby needs a second CPU; this process may use " + std::to_string(cpus.size()));
  ControllerSlot& owner = s.controllers.front();
  if (owner.strength < 2) top.fail("redundancy", "hot_standby needs the owner's strength to be 2 or more (the standby takes half)");
  // The owner where realtime.controller_thread.cpu says (else the first CPU
  // allowed), the standby on the next allowed one.
  const auto at = std::find(cpus.begin(), cpus.end(), s.controller_thread.cpu);
  const std::size_t owner_index = at == cpus.end() ? 0 : static_cast<std::size_t>(at - cpus.begin());
  owner.cpu = cpus[owner_index];
  ControllerSlot standby = owner;
  standby.cpu = cpus[(owner_index + 1) % cpus.size()];
  standby.name = owner.name + "_standby";
  standby.role = ControllerRole::kStandby;
  standby.strength = owner.strength / 2;
  uint32_t id = 1;
  for (const auto& c : s.controllers) id = std::max(id, c.settings.controller_id + 1);
  standby.settings.controller_id = id;
  for (const auto& other : s.controllers) {
    if (other.name == standby.name) top.fail("redundancy", "the standby's name '" + standby.name + "' is taken by another controller");
  }
  s.controllers.push_back(standby);
}

// hosts: {plant: {netns, address}, <controller name>: {netns, address}}, with
// dds.discovery other than loopback: every process on a host of its own.
void parse_hosts(ConfigNode& top, Scenario& s) {
  const nlohmann::json* hosts = top.raw("hosts");
  const bool placed = hosts != nullptr && !hosts->is_null() && !(hosts->is_object() && hosts->empty());
  if (!placed) {
    if (s.discovery != "loopback") top.fail("dds.discovery", s.discovery + " needs hosts: (where each process runs)");
    if (s.isolate_controller_at_s >= 0) top.fail("faults.isolate_controller_at_s", "needs hosts: with a netns for the controller");
    return;
  }
  if (!hosts->is_object()) top.fail("hosts", "expected a map from plant or a controller's name to {netns, address}");
  if (s.discovery == "loopback") top.fail("dds.discovery", "loopback cannot reach other hosts (discovery_server or initial_peers)");
  // Initial peers on either vendor (the same on every host); a discovery
  // server is Fast DDS's.
  const bool one_vendor = std::all_of(s.controllers.begin(), s.controllers.end(),
                                      [&](const ControllerSlot& c) { return c.transport == s.transport; });
  if (!one_vendor) top.fail("hosts", "separate hosts need the same transport for every process");
  if (s.discovery == "discovery_server" && s.transport != TransportKind::kFastDds) {
    top.fail("dds.discovery", "discovery_server is Fast DDS's (transport: fastdds); initial_peers works on either vendor");
  }
  if (s.transport != TransportKind::kFastDds && s.transport != TransportKind::kCycloneDds) {
    top.fail("hosts", "separate hosts need a DDS transport");
  }
  std::vector<std::string> names{"plant"};
  for (const auto& c : s.controllers) names.push_back(c.name);
  for (const auto& [key, value] : hosts->items()) {
    if (std::find(names.begin(), names.end(), key) == names.end()) {
      top.fail("hosts." + key, "no process named '" + key + "' (plant, or a controller's name)");
    }
    ConfigNode n(&value, s.file, "hosts." + key);
    HostPlacement h;
    h.netns = n.text("netns", "");
    if (!h.netns.empty()) n.check_name("netns", h.netns);
    h.address = n.required_text("address");
    n.finish();
    try {
      check_ipv4("address", h.address);
    } catch (const std::invalid_argument& e) {
      n.fail("address", e.what());
    }
    s.hosts[key] = h;
  }
  for (const auto& name : names) {
    if (s.hosts.count(name) == 0) top.fail("hosts", "no host for '" + name + "' (every process needs one)");
  }
  if (s.isolate_controller_at_s >= 0 && s.hosts[s.controllers.front().name].netns.empty()) {
    top.fail("faults.isolate_controller_at_s", "the active controller's host needs a netns to cut");
  }
  // Data-sharing and shared memory only reach processes on the same machine;
  // between hosts every sample goes over the network.
  s.data_sharing = false;
}

// can.faults.KEY: [{node, at_s, duration_s}], the node the plant (if
// plant_allowed) or a controller by name. Real time only: a node gone for a
// while on its own clock would make a lockstep plant wait out its reply
// timeout on every sample of it. Each node takes its windows in order, one at
// a time, at most 16.
std::vector<can::NodeWindow> parse_node_windows(ConfigNode& faults, const Scenario& s, const std::string& key, bool plant_allowed) {
  std::vector<can::NodeWindow> windows;
  const nlohmann::json* list = optional_list(faults, key.c_str());
  if (list == nullptr) return windows;
  for (std::size_t i = 0; i < list->size(); ++i) {
    ConfigNode n(&(*list)[i], s.file, "can.faults." + key + "[" + std::to_string(i) + "]");
    can::NodeWindow w;
    const std::string node = n.required_text("node");
    if (node == "plant" && !plant_allowed) n.fail("node", "the plant sends no heartbeat: name a controller");
    w.node = node == "plant" ? 0u : named_controller(n, s, "node", node).settings.controller_id;
    w.at_s = n.required_number("at_s", 0, s.duration_s);
    w.duration_s = n.required_number("duration_s", 1e-6, 3600);
    n.finish();
    windows.push_back(w);
  }
  if (!windows.empty() && s.mode != RunMode::kRealtime) faults.fail(key, "needs mode: realtime");
  std::stable_sort(windows.begin(), windows.end(), [](const auto& a, const auto& b) {
    return a.node != b.node ? a.node < b.node : a.at_s < b.at_s;
  });
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const auto& w = windows[i];
    if (i > 0 && windows[i - 1].node == w.node && windows[i - 1].at_s + windows[i - 1].duration_s > w.at_s) {
      faults.fail(key, "two windows of one node overlap (at " + std::to_string(w.at_s) + " s)");
    }
    if (std::count_if(windows.begin(), windows.end(), [&](const auto& o) { return o.node == w.node; }) > 16) {
      faults.fail(key, "more than 16 windows for one node");
    }
  }
  return windows;
}

// can: {interface, bitrate_bps, fd, data_bitrate_bps, base_id, timing, heartbeat_timeout_s, check_command_crc,
//       faults: {drop_rate, corrupt_rate, burst_frames, seed, bus_off: [...], heartbeat_loss: [...]}}
// After the controllers: a fault window names its node.
void parse_can(ConfigNode& top, Scenario& s) {
  ConfigNode can = top.child("can");
  s.can.interface = can.name("interface", s.can.interface);
  s.can.bitrate_bps = can.number("bitrate_bps", s.can.bitrate_bps, 10e3, 1e6);
  s.can.fd = can.boolean("fd", s.can.fd);
  s.can.data_bitrate_bps = can.number("data_bitrate_bps", s.can.data_bitrate_bps, 10e3, 8e6);
  s.can.base_id = static_cast<uint32_t>(can.integer("base_id", s.can.base_id, 0, 0x7C0));
  if (s.can.base_id % 0x40 != 0) can.fail("base_id", "must be a multiple of 0x40 (the plant's frames use base .. base + 0x3F)");
  const std::string timing = can.text("timing", "worst_case", {"none", "worst_case", "exact"});
  s.can.timing = timing == "none" ? can::BusTiming::kNone : timing == "exact" ? can::BusTiming::kExact : can::BusTiming::kWorstCase;
  s.can.check_command_crc = can.boolean("check_command_crc", s.can.check_command_crc);
  ConfigNode faults = can.child("faults");
  can::CanFaults& f = s.can.faults;
  f.drop_rate = faults.number("drop_rate", f.drop_rate, 0.0, 0.5);
  f.corrupt_rate = faults.number("corrupt_rate", f.corrupt_rate, 0.0, 0.5);
  f.burst_frames = static_cast<int>(faults.integer("burst_frames", f.burst_frames, 1, 1000));
  f.seed = static_cast<uint64_t>(faults.integer("seed", static_cast<long long>(f.seed), 0, 1LL << 62));
  f.bus_off = parse_node_windows(faults, s, "bus_off", true);
  f.heartbeat_loss = parse_node_windows(faults, s, "heartbeat_loss", false);
  // 0: no consumer (CANopen's consumer time 0). Otherwise at least 2.5 beats
  // (0.2 s apart, 0.24 s at worst in the runs here). Lockstep runs have none:
  // the plant's reply timeout is their watchdog, and a wall-clock consumer
  // would make them depend on the host's timing.
  s.can.heartbeat_timeout_s = can.number("heartbeat_timeout_s", s.can.heartbeat_timeout_s, 0, 60);
  if (s.can.heartbeat_timeout_s > 0 && s.can.heartbeat_timeout_s < 0.5) {
    can.fail("heartbeat_timeout_s", "0 (no consumer) or at least 0.5 s: the nodes beat every 0.2 s");
  }
  if (s.mode != RunMode::kRealtime) s.can.heartbeat_timeout_s = 0.0;
  faults.finish();
  can.finish();
}

// swaps: [{at_s, to, previous: standby | shadow | exit, bumpless: true | false}]
void parse_swaps(ConfigNode& top, Scenario& s) {
  const nlohmann::json* list = optional_list(top, "swaps");
  if (list == nullptr) return;
  for (std::size_t i = 0; i < list->size(); ++i) {
    ConfigNode n(&(*list)[i], s.file, "swaps[" + std::to_string(i) + "]");
    ControlRequest r;
    r.id = i + 1;
    r.action = ControlRequest::Action::kActivate;
    r.at_seq = sample_at(n, s);
    r.target = n.required_text("to");
    const std::string previous = n.text("previous", "standby", {"standby", "shadow", "exit"});
    r.previous = previous == "exit" ? ControllerRole::kExiting : parse_role(previous);
    // false: the controller takes over as constructed (its own bumpless setting aside).
    if (!n.boolean("bumpless", true)) r.args = kActivateCold;
    n.finish();
    named_controller(n, s, "to", r.target);
    s.swaps.push_back(r);
  }
}

// tunings: [{at_s, controller, set: {key: number, ...}}]: the live tuning of
// hilnet control set, at a given sample. The keys must be the controller
// file's; the values are checked again when the controller re-designs.
void parse_tunings(ConfigNode& top, Scenario& s) {
  const nlohmann::json* list = optional_list(top, "tunings");
  if (list == nullptr) return;
  for (std::size_t i = 0; i < list->size(); ++i) {
    ConfigNode n(&(*list)[i], s.file, "tunings[" + std::to_string(i) + "]");
    ControlRequest r;
    r.id = s.swaps.size() + i + 1;  // after the swaps': ids name requests in the controllers' reports
    r.action = ControlRequest::Action::kSet;
    r.at_seq = sample_at(n, s);
    r.target = n.required_text("controller");
    const ControllerSlot& slot = named_controller(n, s, "controller", r.target);
    const nlohmann::json* set = n.raw("set");
    if (set == nullptr || !set->is_object() || set->empty()) n.fail("set", "expected a mapping of parameter: value");
    for (const auto& [key, value] : set->items()) {
      if (const std::string why = tuning_problem(slot.params, key); !why.empty()) {
        n.fail("set." + key, why + " in " + slot.settings.file);
      }
      if (!value.is_number()) n.fail("set." + key, "expected a number, got " + value.dump());
      r.args += (r.args.empty() ? "" : " ") + key + "=" + value.dump();
    }
    n.finish();
    s.tunings.push_back(r);
  }
}

// One path of the emulated link: delay_us, jitter_us, jitter: uniform | normal
// | empirical (empirical_us, filled from empirical_file by load_scenario), loss.
LinkPathSettings parse_link_path(ConfigNode& n) {
  LinkPathSettings p;
  p.delay_s = n.number("delay_us", 0.0, 0.0, 1e6) * 1e-6;
  p.jitter_s = n.number("jitter_us", 0.0, 0.0, 1e6) * 1e-6;
  const std::string kind = n.text("jitter", "uniform", {"uniform", "normal", "empirical"});
  p.jitter = kind == "normal" ? LinkPathSettings::Jitter::kNormal
             : kind == "empirical" ? LinkPathSettings::Jitter::kEmpirical
                                   : LinkPathSettings::Jitter::kUniform;
  n.text("empirical_file", "");
  for (double us : n.numbers("empirical_us", {})) {
    if (!(us >= 0.0)) n.fail("empirical_us", "latencies must be >= 0 us");
    p.empirical_s.push_back(us * 1e-6);
  }
  if (p.jitter == LinkPathSettings::Jitter::kEmpirical && p.empirical_s.empty()) {
    n.fail("jitter", "empirical needs empirical_file (a previous run's samples.csv) or empirical_us");
  }
  p.loss = n.number("loss", 0.0, 0.0, 1.0);
  return p;
}

// link: the command path's keys at the top (link.delay_us is the added delay
// from controller to plant), the measurement path's under link.measurement.
LinkSettings parse_link(ConfigNode n) {
  LinkSettings l;
  l.seed = static_cast<uint64_t>(n.integer("seed", 1, 0, 1LL << 62));
  ConfigNode m = n.child("measurement");
  l.measurement = parse_link_path(m);
  m.finish();
  l.command = parse_link_path(n);
  n.finish();
  return l;
}

// The loop latencies of a previous run (its samples.csv latency_us column),
// for link.jitter: empirical.
std::vector<double> read_latencies_us(const std::string& path, const std::string& key) {
  constexpr std::uintmax_t kMaxBytes = 256u << 20;  // a 10-minute 5 kHz run's samples.csv is about 150 MB
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw ConfigError(key + ": '" + path + "' is not a file");
  if (fs::file_size(path, ec) > kMaxBytes) throw ConfigError(key + ": '" + path + "' is larger than 256 MiB");
  std::ifstream in(path);
  if (!in) throw ConfigError(key + ": cannot read '" + path + "'");
  std::string line;
  std::getline(in, line);
  int column = -1, i = 0;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ','); ++i) {
    if (name == "latency_us") column = i;
  }
  if (column < 0) throw ConfigError(key + ": '" + path + "' has no latency_us column (expected a run's samples.csv)");
  std::vector<double> out;
  for (std::size_t line_no = 2; std::getline(in, line); ++line_no) {
    std::stringstream row(line);
    std::string cell;
    for (int j = 0; j <= column && std::getline(row, cell, ','); ++j) {
    }
    if (cell.empty()) continue;
    char* end = nullptr;
    const double us = std::strtod(cell.c_str(), &end);
    if (end == cell.c_str() || *end != '\0' || !std::isfinite(us)) {
      throw ConfigError(key + ": '" + path + "' line " + std::to_string(line_no) + ": latency_us '" +
                        cell.substr(0, 20) + "' is not a number");
    }
    out.push_back(us);
  }
  if (out.empty()) throw ConfigError(key + ": '" + path + "' has no answered samples");
  return out;
}

void resolve_empirical_files(nlohmann::json& tree, const std::string& scenario_path) {
  if (!tree.contains("link") || !tree["link"].is_object()) return;
  for (nlohmann::json* node : {&tree["link"], tree["link"].contains("measurement") ? &tree["link"]["measurement"] : nullptr}) {
    if (node == nullptr || !node->is_object() || !node->contains("empirical_file")) continue;
    if (!(*node)["empirical_file"].is_string()) throw ConfigError(scenario_path + ": link.empirical_file: expected a path");
    fs::path file((*node)["empirical_file"].get<std::string>());
    if (file.is_relative() && !fs::exists(file)) file = fs::path(scenario_path).parent_path() / file;
    (*node)["empirical_us"] = read_latencies_us(file.string(), scenario_path + ": link.empirical_file");
  }
}

// A plugin plant's library is relative to the scenario; the processes read
// the resolved tree from the run's directory, so it is made absolute here.
void resolve_plant_library(nlohmann::json& tree, const std::string& scenario_path) {
  if (!tree.contains("plant") || !tree["plant"].is_object()) return;
  nlohmann::json& plant = tree["plant"];
  if (!plant.contains("library") || !plant["library"].is_string()) return;  // the reader names what is wrong
  const fs::path library(plant["library"].get<std::string>());
  if (library.is_relative()) plant["library"] = fs::weakly_canonical(fs::path(scenario_path).parent_path() / library).string();
}

// injection: a stepped sine into the bearing's summing junction (Fig. 3-6):
// {amplitude_v, end_amplitude_v, from_hz, to_hz, points | frequencies_hz, settle_cycles,
//  measure_cycles, start_s, input_gain, source_gain}.
void parse_injection(ConfigNode& top, Scenario& s) {
  if (!top.has("injection")) return;
  ConfigNode n = top.child("injection");
  if (s.plant != PlantType::kBearing) n.fail("amplitude_v", "only the bearing has a summing junction in front of its A/D");
  SteppedSineSettings sine;
  sine.amplitude_v = n.number("amplitude_v", sine.amplitude_v, 1e-6, 10);
  sine.end_amplitude_v = n.number("end_amplitude_v", 0.0, 0.0, 10);
  sine.settle_cycles = n.number("settle_cycles", sine.settle_cycles, 0, 1e4);
  sine.measure_cycles = n.number("measure_cycles", sine.measure_cycles, 1, 1e4);
  sine.start_s = n.number("start_s", sine.start_s, 0, s.duration_s);
  const double nyquist = s.sample_rate_hz / 2;
  if (n.has("frequencies_hz")) {
    sine.frequencies_hz = n.numbers("frequencies_hz", {});
  } else {
    const double from = n.number("from_hz", 10, 1e-3, nyquist), to = n.number("to_hz", 300, 1e-3, nyquist);
    const long long points = n.integer("points", 25, 1, 10000);
    if (!(to > from) && points > 1) n.fail("to_hz", "must be above from_hz");
    for (long long i = 0; i < points; ++i) {
      const double u = points > 1 ? static_cast<double>(i) / static_cast<double>(points - 1) : 0.0;
      sine.frequencies_hz.push_back(from * std::pow(to / from, u));  // log-spaced
    }
  }
  for (double f : sine.frequencies_hz) {
    if (!(f > 0 && f < nyquist)) n.fail("frequencies_hz", std::to_string(f) + " Hz is not between 0 and the Nyquist frequency");
  }
  s.bearing.junction.enabled = true;
  s.bearing.junction.input_gain = n.number("input_gain", s.bearing.junction.input_gain, 0, 1);
  s.bearing.junction.source_gain = n.number("source_gain", s.bearing.junction.source_gain, 0, 1);
  n.finish();
  s.bearing.junction.source = SteppedSine(sine, 1.0 / s.sample_rate_hz);
  if (s.bearing.junction.source.end_s() > s.duration_s + 1e-12) {
    top.fail("duration_s", "the stepped sine needs " + std::to_string(s.bearing.junction.source.end_s()) +
                               " s; the run lasts " + std::to_string(s.duration_s) + " s");
  }
}

bool on_off(const ConfigNode& n, const std::string& key, const nlohmann::json& v) {
  if (v.is_boolean()) return v.get<bool>();
  if (v.is_string() && (v == "on" || v == "off")) return v == "on";
  n.fail(key, "expected on or off");
}

// security: on | off | {enabled: on | off, dir: PATH,
//            protection: {periodic: none | origin | rtps_origin | sign | encrypt},
//            try_across_vendors: false | true}
// protection.periodic's default depends on the vendor, whose own default
// depends on whether the run is secured: parse_scenario fills it in.
void parse_security(ConfigNode& top, SecuritySettings& sec) {
  const nlohmann::json* v = top.raw("security");
  if (v == nullptr || v->is_null()) return;
  if (!v->is_object()) {
    sec.enabled = on_off(top, "security", *v);
    return;
  }
  ConfigNode n = top.child("security");
  const nlohmann::json* enabled = n.raw("enabled");
  sec.enabled = enabled == nullptr || on_off(n, "enabled", *enabled);
  sec.dir = n.text("dir", "");
  sec.try_across_vendors = n.boolean("try_across_vendors", false);
  ConfigNode p = n.child("protection");
  sec.periodic_named = p.has("periodic");
  using Protection = SecuritySettings::Protection;
  const std::string periodic = p.text("periodic", "none", {"none", "origin", "rtps_origin", "sign", "encrypt"});
  for (Protection kind : {Protection::kNone, Protection::kOrigin, Protection::kRtpsOrigin, Protection::kSign,
                          Protection::kEncrypt})
    if (periodic == protection_name(kind)) sec.periodic = kind;
  p.finish();
  n.finish();
}

// The plant holds its log in memory (allocated before the loop starts), and
// the report reads it back as a table: a run whose log would not fit is
// refused here rather than dying of bad_alloc mid-run.
void check_log_fits(const ConfigNode& top, const Scenario& s) {
  constexpr double kBudgetBytes = 2.0 * (1u << 30);
  // The report's samples table: about 64 columns for hilnet's plants; a
  // plugin plant may have up to 16 channels each way and 8 truths, 128.
  const double kTableBytesPerSample = (s.plant == PlantType::kPlugin ? 128 : 64) * sizeof(double);
  const uint64_t logged = s.session.log_samples > 0 ? std::min(s.session.log_samples, s.session.samples) : s.session.samples;
  // The plant's kind is not built yet: count the widest row any plant may log.
  const double row_bytes = sizeof(double) * static_cast<double>(SampleLayout(kMaxChannels, kMaxChannels, kMaxTruths).width);
  const double bytes = static_cast<double>(logged) * (row_bytes + kTableBytesPerSample);
  if (bytes <= kBudgetBytes) return;
  std::ostringstream os;
  os << s.duration_s << " s at " << s.sample_rate_hz << " Hz logs " << logged << " samples, ";
  os.precision(3);
  os << bytes / (1u << 30) << " GiB in memory, more than the 2 GiB a run may log: set log.keep_last_s (a ring log of the last seconds; "
        "latency and misses still count every sample) or shorten the run";
  top.fail(s.session.log_samples > 0 ? "log.keep_last_s" : "duration_s", os.str());
}

RealtimeSettings parse_thread(ConfigNode n) {
  RealtimeSettings s;
  s.lock_memory = n.boolean("lock_memory", s.lock_memory);
  s.fifo_priority = static_cast<int>(n.integer("fifo_priority", 0, 0, 99));
  s.cpu = static_cast<int>(n.integer("cpu", -1, -1, 1023));
  n.finish();
  return s;
}

}  // namespace

// On the bus every controller is a node with IDs of its own (1..kMaxNodes)
// and its strength goes out in one byte; the bus has no DDS-Security.
void check_bus_nodes(const Scenario& s) {
  if (s.security.enabled) throw ConfigError(s.file + ": security: transport: socketcan has no DDS-Security; a secured scenario runs over DDS");
  // The descriptor frame carries the rate as a whole number of hertz in 16 bits.
  if (s.sample_rate_hz != std::round(s.sample_rate_hz) || s.sample_rate_hz > 65535) {
    throw ConfigError(s.file + ": sample_rate_hz: " + std::to_string(s.sample_rate_hz) +
                      ": on the bus a whole number of hertz up to 65535");
  }
  for (const auto& c : s.controllers) {
    if (c.settings.controller_id < 1 || c.settings.controller_id > can::kMaxNodes) {
      throw ConfigError(s.file + ": controller '" + c.name + "': id " + std::to_string(c.settings.controller_id) +
                        ": a node of the bus is 1.." + std::to_string(can::kMaxNodes));
    }
    // A scheduled swap outbids the strongest configured strength by its number.
    if (c.strength + s.swaps.size() > 255) {
      throw ConfigError(s.file + ": controller '" + c.name + "': strength " + std::to_string(c.strength) +
                        ": on the bus a strength and the swaps' bids above it fit in one byte (at most 255)");
    }
  }
}

Scenario parse_scenario(const nlohmann::json& tree, const std::string& file) {
  Scenario s;
  s.file = file;
  s.tree = tree;
  ConfigNode top(&tree, file, "");
  s.name = top.required_text("scenario");
  top.text("description", "");
  // A built-in plant by name, or a plugin's mapping; its parameters are read below.
  const nlohmann::json* plant = top.raw("plant");
  const PlantKind& kind = plant != nullptr && plant->is_object() ? plant_kind(PlantType::kPlugin)
                                                                 : built_in_plant_kind(top.required_text("plant", built_in_plant_names()));
  s.plant = kind.type;
  s.plant_name = kind.name;
  s.mode = read_enum(top.required_text("mode", names_of(kRunModes)), kRunModes);
  parse_security(top, s.security);
  s.transport = read_enum(top.text("transport", to_string(default_transport(s.security.enabled)), names_of(kTransports)),
                          kTransports);
  if (!s.security.periodic_named) s.security.periodic = default_periodic_protection(s.transport);
  s.duration_s = top.required_number("duration_s", 1e-3, 3600);
  s.sample_rate_hz = top.number("sample_rate_hz", s.sample_rate_hz, 1, 1e6);
  s.session.sample_rate_hz = s.sample_rate_hz;
  s.session.samples = static_cast<uint64_t>(std::llround(s.duration_s * s.sample_rate_hz));
  kind.read(top, s);
  s.instance = top.name("instance", s.plant_name);
  parse_injection(top, s);

  ConfigNode wd = top.child("watchdog");
  s.session.watchdog_timeout_s = wd.number("timeout_s", s.session.watchdog_timeout_s, 1.0 / s.sample_rate_hz, 60);
  s.session.watchdog_startup_grace_s = wd.number("startup_grace_s", s.session.watchdog_startup_grace_s, 0, 60);
  wd.finish();
  ConfigNode safety = top.child("safety");
  s.session.hold_last_command_samples =
      static_cast<uint64_t>(safety.integer("hold_last_command_samples", 0, 0, 1000000));
  s.session.failover_after_samples = static_cast<uint64_t>(
      safety.integer("failover_after_samples", static_cast<long long>(s.session.failover_after_samples), 1, 1000000));
  // The declared ids are filled in below, once every controller (the hot standby too) is known.
  s.accept_undeclared_controllers = safety.boolean("accept_undeclared_controllers", false);
  safety.finish();
  ConfigNode log = top.child("log");
  // The plant keeps the last keep_last_s of samples (0: all); whole-run
  // latency and misses are counted regardless (a soak's bounded memory).
  const double keep_s = log.number("keep_last_s", 0.0, 0.0, 3600);
  s.session.log_samples = keep_s > 0 ? std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(keep_s * s.sample_rate_hz))) : 0;
  log.finish();
  check_log_fits(top, s);

  ConfigNode ls = top.child("lockstep");
  s.lockstep.latency_s = ls.number("latency_s", s.lockstep.latency_s, 0, 100.0 / s.sample_rate_hz);
  s.lockstep.reply_timeout_s = ls.number("reply_timeout_s", s.lockstep.reply_timeout_s, 1e-3, 60);
  s.lockstep.resend_interval_s = ls.number("resend_interval_s", s.lockstep.resend_interval_s, 1e-4, 10);
  s.lockstep.answer_spin_s = ls.number("answer_spin_s", s.lockstep.answer_spin_s, 0, 0.01);
  ls.finish();

  s.link = parse_link(top.child("link"));

  ConfigNode rt = top.child("realtime");
  s.realtime.actuate_on_arrival = rt.text("actuation", "on_arrival", {"on_arrival", "next_sample"}) == "on_arrival";
  s.realtime.start_delay_s = rt.number("start_delay_s", s.realtime.start_delay_s, 0, 60);
  s.realtime.spin_before_sample_s = rt.number("spin_before_sample_s", s.realtime.spin_before_sample_s, 0, 1.0 / s.sample_rate_hz);
  s.plant_thread = parse_thread(rt.child("plant_thread"));
  s.controller_thread = parse_thread(rt.child("controller_thread"));
  s.stall_detector = rt.boolean("stall_detector", s.stall_detector);
  rt.finish();

  ConfigNode dds = top.child("dds");
  s.command_deadline_periods = dds.number("command_deadline_periods", s.command_deadline_periods, 1, 1e6);
  s.data_sharing = dds.boolean("data_sharing", s.data_sharing);
  s.dds_wake = read_enum(dds.text("wake", "wait", names_of(kDdsWakes)), kDdsWakes);
  // 230: Cyclone DDS's largest domain id (RTPS ports allow 232); one bound for
  // both vendors, so a scenario can change vendors and the security documents
  // (deploy/security) grant one range that both accept.
  s.dds_domain = static_cast<int>(dds.integer("domain_id", -1, -1, 230));
  s.failover_command_qos = dds.text("command_qos", "plain", {"plain", "failover"}) == "failover";
  s.discovery = dds.text("discovery", s.discovery, {"loopback", "discovery_server", "initial_peers"});
  s.discovery_server_port = static_cast<int>(dds.integer("discovery_server_port", s.discovery_server_port, 1, 65535));
  dds.finish();

  top.required_text("controller");
  ControllerSlot first;
  const std::string controller_file = top.text("controller_file", "");
  if (!top.has("controller_params")) top.fail("controller_params", "missing (load the scenario with hilnet, which reads the controller file)");
  parse_controller_params(ConfigNode(&tree["controller_params"], controller_file.empty() ? file : controller_file,
                                     "controller_params"),
                          first.settings);
  top.skip("controller_params");
  first.settings.reference = parse_reference(top.child("reference"));
  ConfigNode ctl = top.child("controller_client");
  first.settings.controller_id = static_cast<uint32_t>(ctl.integer("id", 1, 1, 1 << 30));
  s.controller_idle_exit_s = ctl.number("idle_exit_s", s.controller_idle_exit_s, 0.01, 3600);
  first.params = tree["controller_params"];
  first.name = ctl.name("name", first.settings.name);
  first.strength = static_cast<uint32_t>(ctl.integer("strength", first.strength, 1, 1 << 30));
  first.bumpless = ctl.boolean("bumpless", true);
  first.transport = controller_transport(ctl, s);
  ctl.finish();
  s.controllers.push_back(first);
  parse_extra_controllers(top, s);
  add_hot_standby(top, s);
  if (!s.accept_undeclared_controllers) {
    for (const auto& c : s.controllers) s.session.declared_controller_ids.push_back(c.settings.controller_id);
  }
  parse_swaps(top, s);
  parse_tunings(top, s);
  parse_can(top, s);

  ConfigNode faults = top.child("faults");
  s.kill_controller_at_s = faults.number("kill_controller_at_s", -1.0, -1.0, 3600);
  s.isolate_controller_at_s = faults.number("isolate_controller_at_s", -1.0, -1.0, 3600);
  faults.finish();
  parse_hosts(top, s);
  top.finish();

  auto on_cyclone = [&] { return uses_vendor(s, TransportKind::kCycloneDds); };
  auto on_fastdds = [&] { return uses_vendor(s, TransportKind::kFastDds); };
  if (s.dds_wake == DdsWake::kListener && !is_dds(s.transport)) {
    throw ConfigError(file + ": dds.wake: listener is a DDS design; transport: socketcan has none");
  }
  // Fast DDS 2.9.1 sends its DH public key as raw bytes where Cyclone DDS 0.10.2
  // reads an ASN.1 integer (eProsima/Fast-DDS#3802): secured, they never
  // finish a handshake. Each vendor secures its own runs.
  if (s.security.enabled && on_cyclone() && on_fastdds() && !s.security.try_across_vendors) {
    throw ConfigError(file + ": security: on needs every process on one DDS vendor (Fast DDS 2.9 and Cyclone DDS 0.10 "
                             "fail each other's DDS-Security handshake, docs/security.md; security.try_across_vendors "
                             "runs it anyway)");
  }
  if (s.security.enabled && on_cyclone() && !cyclonedds::security_plugins_found()) {
    throw ConfigError(file + ": security: on over transport: cyclonedds needs Cyclone DDS's security plugins "
                             "(libdds_security_auth.so), which this build did not find");
  }
  // iceoryx hands samples from one process to another past DDS-Security's
  // access control and encryption.
  if (s.data_sharing && s.security.enabled && on_cyclone()) {
    throw ConfigError(file + ": dds.data_sharing: true over transport: cyclonedds (iceoryx) bypasses DDS-Security; "
                             "a secured scenario keeps it off");
  }
  if (s.transport == TransportKind::kSocketCan && s.plant == PlantType::kPlugin) {
    throw ConfigError(file + ": transport: socketcan carries the built-in plants' frames (hilnet can dbc); a plugin plant runs over fastdds");
  }
  if (s.transport == TransportKind::kSocketCan) check_bus_nodes(s);
  if ((s.controllers.size() > 1 || !s.swaps.empty() || !s.tunings.empty()) && s.mode == RunMode::kInprocess) {
    throw ConfigError(file + ": mode: inprocess runs one controller; use lockstep or realtime");
  }
  if (std::fabs(s.controller().sample_rate_hz - s.sample_rate_hz) > 1e-9 * s.sample_rate_hz) {
    throw ConfigError((controller_file.empty() ? file : controller_file) + ": sample_rate_hz: controller designed for " +
                      std::to_string(s.controller().sample_rate_hz) + " Hz, scenario samples at " +
                      std::to_string(s.sample_rate_hz) + " Hz");
  }
  return s;
}

TransportKind default_transport(bool secured) { return secured ? TransportKind::kCycloneDds : TransportKind::kFastDds; }

SecuritySettings::Protection default_periodic_protection(TransportKind t) {
  return t == TransportKind::kCycloneDds ? SecuritySettings::Protection::kRtpsOrigin : SecuritySettings::Protection::kNone;
}

const char* protection_name(SecuritySettings::Protection p) {
  switch (p) {
    case SecuritySettings::Protection::kNone: return "none";
    case SecuritySettings::Protection::kOrigin: return "origin";
    case SecuritySettings::Protection::kRtpsOrigin: return "rtps_origin";
    case SecuritySettings::Protection::kSign: return "sign";
    case SecuritySettings::Protection::kEncrypt: return "encrypt";
  }
  return "?";
}

namespace {

// Every law is checked by building it against the plant before anything
// starts: a design that fails (LQG, the stage's), a user's library's ABI, its
// module's syntax, its parameters. Only here (hilnet's own process) and in
// the controller processes: the plant process never designs or loads a law.
void check_laws(const Scenario& s) {
  const PlantDescriptor plant = make_plant(s)->descriptor(s.instance, s.sample_rate_hz);
  for (const auto& slot : s.controllers) {
    try {
      ControllerCore check(slot.settings, plant);
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      throw ConfigError(slot.settings.file + ": " + e.what());
    }
  }
}

}  // namespace

const char* to_string(RunMode mode) { return name_in(mode, kRunModes); }
const char* to_string(TransportKind transport) { return name_in(transport, kTransports); }

bool uses_vendor(const Scenario& s, TransportKind vendor) {
  return s.transport == vendor || std::any_of(s.controllers.begin(), s.controllers.end(),
                                              [vendor](const ControllerSlot& c) { return c.transport == vendor; });
}

std::unique_ptr<PlantModel> make_plant(const Scenario& s) { return plant_kind(s.plant).make(s); }

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  nlohmann::json tree = load_yaml_file(path);
  if (!tree.is_object()) throw ConfigError(path + ": expected a mapping at the top");
  // Overrides of a controller name (controller, extra_controllers.N.controller)
  // must apply before its file is read.
  auto names_a_controller = [](const std::string& key) {
    return key == "controller" || (key.rfind("extra_controllers.", 0) == 0 && key.size() > 11 &&
                                   key.compare(key.size() - 11, 11, ".controller") == 0);
  };
  std::vector<std::pair<std::string, nlohmann::json>> sets;
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError("--set " + o + ": expected key=value");
    sets.emplace_back(o.substr(0, eq), parse_scalar(o.substr(eq + 1)));
  }
  for (const auto& [key, value] : sets) {
    if (names_a_controller(key)) set_dotted(tree, key, value);
  }
  // `controller:` names a controller file, or is the controller file's
  // mapping itself (inline, its paths relative to the scenario).
  auto read_controller = [&](nlohmann::json& holder) {
    if (!holder.contains("controller")) return;
    nlohmann::json& c = holder["controller"];
    if (c.is_string()) {
      const std::string file = resolve_controller_file(c.get<std::string>(), path);
      holder["controller_file"] = file;
      holder["controller_params"] = load_yaml_file(file);
    } else if (c.is_object()) {
      holder["controller_file"] = fs::weakly_canonical(path).string();
      holder["controller_params"] = c;
      c = c.contains("name") && c["name"].is_string() ? c["name"] : nlohmann::json("inline");
    }
  };
  read_controller(tree);
  if (tree.contains("extra_controllers") && tree["extra_controllers"].is_array()) {
    for (auto& extra : tree["extra_controllers"]) {
      if (extra.is_object()) read_controller(extra);
    }
  }
  for (const auto& [key, value] : sets) {
    // `security: on` is short for {enabled: on}: --set security.dir=... applies to either.
    if (key.rfind("security.", 0) == 0 && tree.contains("security") && !tree["security"].is_object() &&
        !tree["security"].is_null()) {
      tree["security"] = nlohmann::json{{"enabled", tree["security"]}};
    }
    if (!names_a_controller(key)) set_dotted(tree, key, value);
  }
  resolve_empirical_files(tree, path);
  resolve_plant_library(tree, path);
  record_plugin_plant_kind(tree, path);
  Scenario s = parse_scenario(tree, path);
  check_laws(s);
  return s;
}

}  // namespace hilnet
