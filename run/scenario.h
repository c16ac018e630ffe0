// A scenario: the whole description of one run, validated before anything starts.
// Not real-time safe.
#pragma once

#include "common/config_node.h"
#include "common/realtime_thread.h"
#include "controller_client/controller_core.h"
#include "plant_server/bearing_plant.h"
#include "plant_server/plant_session.h"
#include "plant_server/server_loop.h"
#include "plant_server/stage_plant.h"
#include "plant_server/stepper_plant.h"
#include "transport/dds_options.h"
#include "transport/socketcan/can_settings.h"

#include <nlohmann/json.hpp>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hilnet {

// One controller process of the plant.
// A DDS vendor or the CAN bus. Both DDS backends speak RTPS to each other, so
// the plant and each controller may use either (mixed vendors).
enum class TransportKind { kFastDds, kCycloneDds, kSocketCan };
inline bool is_dds(TransportKind t) { return t != TransportKind::kSocketCan; }

struct ControllerSlot {
  std::string name;                 // unique among the plant's controllers (requests name it)
  ControllerSettings settings;
  nlohmann::json params;            // its controller file's tree, which live tuning edits
  ControllerRole role = ControllerRole::kActive;
  uint32_t strength = 10;           // ownership strength of its command writer at the start
  bool bumpless = true;             // track the applied values and blend in on takeover
  bool authorised = true;           // with security on: its permissions allow publishing commands
  TransportKind transport = TransportKind::kFastDds;  // its process's DDS vendor (default: the scenario's transport)
  int cpu = -1;                     // pins its loop thread here, over realtime.controller_thread.cpu (-1: that)
};

// security: DDS-Security (docs/security.md). `security: on` is short for
// {enabled: on}.
struct SecuritySettings {
  // What guards each measurement and command (docs/security.md):
  // kNone access control only; kOrigin each submessage signed with origin
  // authentication (a MAC per receiver, keyed for that receiver alone);
  // kRtpsOrigin each whole RTPS message signed so; kSign / kEncrypt the
  // payload signed / encrypted with one key every matched reader holds.
  enum class Protection { kNone, kOrigin, kRtpsOrigin, kSign, kEncrypt };
  bool enabled = false;
  // security.dir: the CA, governance and identities, made beforehand with
  // deploy/security/ (a deployment); empty: hilnet run makes a fresh set per run.
  std::string dir;
  // security.protection.periodic: the protection of measurements and
  // commands (the rare topics are always encrypted and origin-signed).
  Protection periodic = Protection::kNone;
  bool periodic_named = false;  // the scenario named it (else the vendor's default, or what security.dir's governance gives)
  // security.try_across_vendors: run a secured scenario with processes on
  // both vendors anyway (refused otherwise: their handshakes fail each
  // other when Fast DDS begins, docs/security.md), for that experiment.
  bool try_across_vendors = false;
};

const char* protection_name(SecuritySettings::Protection p);

// The DDS vendor of a scenario, or of a tool joining a run, that names none:
// Cyclone DDS when secured, Fast DDS otherwise. Cyclone DDS 0.10 refuses an
// unprotected submessage where the governance asks for origin
// authentication; Fast DDS 2.9.1 applies it (docs/security.md, measured with
// tests/security/rtps_forger.cc), so only Cyclone can authenticate the loop.
TransportKind default_transport(bool secured);
// What guards measurements and commands when the scenario names nothing:
// RTPS messages signed with origin authentication on Cyclone DDS (the
// cheapest kind that stops forgery there, docs/performance.md), access
// control only on Fast DDS, where no kind stops it.
SecuritySettings::Protection default_periodic_protection(TransportKind t);

// Where a process runs when plant and controllers sit on separate hosts: a
// network namespace (deploy/netns; empty: this one) and the host's address.
struct HostPlacement {
  std::string netns;
  std::string address;
};

// The plant kinds of run/plant_registry.cc.
enum class PlantType { kBearing, kStepper, kStage, kPlugin };

// How the loop's time runs: real time on CLOCK_MONOTONIC; lockstep, simulated
// time over a transport (deterministic); in process, simulated time in one
// process with no transport.
enum class RunMode { kRealtime, kLockstep, kInprocess };
// What the scenario and summary.json call them: "realtime", "fastdds", ...
const char* to_string(RunMode mode);
const char* to_string(TransportKind transport);

struct Scenario {
  std::string name;
  std::string file;
  PlantType plant = PlantType::kBearing;
  std::string plant_name = "bearing";  // the built-in's name, or the plugin's model kind()
  UserCodeSource plant_plugin;         // plant: {type: plugin, library, params}
  std::string instance = "bearing";
  RunMode mode = RunMode::kRealtime;
  TransportKind transport = TransportKind::kFastDds;
  can::CanSettings can;                // can: (transport: socketcan)
  double duration_s = 3.0;
  double sample_rate_hz = 5000.0;
  BearingParams bearing;
  StepperParams stepper;
  StageParams stage;
  SessionSettings session;
  LockstepSettings lockstep;
  LinkSettings link;                   // link: emulated delay, jitter and loss on both paths
  RealtimeLoopSettings realtime;
  RealtimeSettings plant_thread;
  RealtimeSettings controller_thread;
  // realtime.stall_detector: canaries per CPU and the loop threads' run delay,
  // each miss and trip attributed in summary.json's "stalls" (DDS runs).
  bool stall_detector = true;
  std::vector<ControllerSlot> controllers;  // every controller process; the others from extra_controllers
  std::vector<ControlRequest> swaps;   // scheduled hand-overs (swaps: [{at_s, to, previous}])
  std::vector<ControlRequest> tunings;  // scheduled parameter changes (tunings: [{at_s, controller, set: {k: v}}])
  double kill_controller_at_s = -1.0;  // fault injection: SIGKILL the controller then
  // safety.accept_undeclared_controllers: true lets the plant apply commands
  // from ids no controller of the run has (the check's counterpart only).
  bool accept_undeclared_controllers = false;
  double isolate_controller_at_s = -1.0;  // fault injection: its host's links go down then (hosts:)
  // hosts: {plant: {netns, address}, <controller name>: {...}}: every process
  // on its own host; empty: all on this host over loopback.
  std::map<std::string, HostPlacement> hosts;
  std::string discovery = "loopback";  // dds.discovery: loopback | discovery_server | initial_peers
  int discovery_server_port = 11811;   // dds.discovery_server_port (the server runs on the plant's host)
  double controller_idle_exit_s = 2.0; // a controller with no measurements this long exits
  double command_deadline_periods = 5.0;
  bool failover_command_qos = false;   // dds.command_qos: plain | failover
  // dds.data_sharing: shared memory between local processes of one vendor,
  // off by default. On Fast DDS, data-sharing (like the SHM transport, which
  // the shipped profiles leave out) puts a mutex in /dev/shm that a SIGKILLed
  // peer can leave locked; the plant then aborts (docs/security.md). On
  // Cyclone DDS, iceoryx carries the periodic topics; the run starts and
  // stops its broker (deploy/cli/iceoryx_broker.h).
  bool data_sharing = false;
  DdsWake dds_wake = DdsWake::kWait;   // dds.wake: wait | listener (transport/dds_options.h)
  int dds_domain = -1;                 // dds.domain_id; -1: each run picks its own
  SecuritySettings security;
  nlohmann::json tree;                 // the resolved tree, as written to run_config.json

  // The first controller, active from the start; its reference is the run's.
  const ControllerSettings& controller() const { return controllers.front().settings; }
};

// Reads a scenario file, resolves its controller file (a name in
// deploy/controllers/ or a path relative to the scenario), applies the
// overrides "key=value" and validates everything.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides);

// Whether the plant or any controller runs over this vendor.
bool uses_vendor(const Scenario& s, TransportKind vendor);

// Validates an already resolved tree (what plant_server and controller_client read).
Scenario parse_scenario(const nlohmann::json& tree, const std::string& file);

// The emulated plant the scenario names, with its parameters (run/plant_registry.cc).
std::unique_ptr<PlantModel> make_plant(const Scenario& s);

// Where shipped scenarios and controller files live.
std::string source_dir();

}  // namespace hilnet
