#include "run/plant_registry.h"

#include "plant_server/bearing_config.h"
#include "plant_server/plugin_plant.h"
#include "plant_server/stage_config.h"
#include "plant_server/stepper_config.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hilnet {

namespace {

// RK4 is stable on a first-order lag of bandwidth f for steps up to
// 2.785 / (2 pi f), and on a lightly damped mode of frequency f up to
// 2.83 / (2 pi f). The exact-current integrator leaves the amplifier's 12 kHz
// lag out of RK4; the plain RK4 needs 37 us or less for it (20 substeps at 5 kHz).
void check_bearing_step(ConfigNode& top, const Scenario& s) {
  const BearingParams& b = s.bearing;
  const bool amplifier_in_rk4 = b.integrator == BearingParams::Integrator::kRk4;
  struct Pole {
    const char* name;
    double hz;
    double stable_step_x_w;
  };
  // An overdamped mode's faster real pole sits at w (zeta + sqrt(zeta^2 - 1)).
  const double zeta = b.mode.damping_ratio;
  const bool overdamped = zeta >= 1.0;
  const double mode_hz = !b.mode.enabled ? 0.0 : overdamped ? b.mode.frequency_hz * (zeta + std::sqrt(zeta * zeta - 1.0))
                                                            : b.mode.frequency_hz;
  const Pole poles[] = {{"amplifier lag", amplifier_in_rk4 ? b.amplifier.bandwidth_hz : 0.0, 2.785},
                        {"rc_filter lag", b.rc_filter.bandwidth_hz, 2.785},
                        {"structural mode", mode_hz, overdamped ? 2.785 : 2.83}};
  const Pole* fastest = nullptr;
  double h_max_s = INFINITY;
  for (const Pole& p : poles) {
    if (p.hz <= 0) continue;
    const double h = p.stable_step_x_w / (2.0 * M_PI * p.hz);
    if (h < h_max_s) h_max_s = h, fastest = &p;
  }
  const double h_s = 1.0 / (s.sample_rate_hz * b.substeps);
  if (fastest == nullptr || h_s <= h_max_s) return;
  const int needed = static_cast<int>(std::ceil(1.0 / (s.sample_rate_hz * h_max_s)));
  std::ostringstream os;
  os << "RK4 step 1/(" << s.sample_rate_hz << " Hz x ";
  os.precision(3);
  os << b.substeps << ") = " << h_s * 1e6 << " us is unstable for the " << fastest->hz * 1e-3 << " kHz "
     << fastest->name << " (largest stable step " << h_max_s * 1e6 << " us): set bearing.substeps to " << needed
     << " or more";
  top.fail("bearing.substeps", os.str());
}

// The exact-current step gives the structural mode the force transient's
// impulse as if the mode were free over it: right while the mode is slow
// beside the amplifier (270 Hz against 12 kHz); past a tenth of it, plain RK4.
void check_bearing_integrator(ConfigNode& top, const Scenario& s) {
  const BearingParams& b = s.bearing;
  if (b.integrator != BearingParams::Integrator::kExactCurrent || !b.mode.enabled || b.amplifier.bandwidth_hz <= 0) return;
  if (b.mode.frequency_hz <= 0.1 * b.amplifier.bandwidth_hz) return;
  std::ostringstream os;
  os << "exact_current treats a " << b.mode.frequency_hz << " Hz structural mode as slow beside the "
     << b.amplifier.bandwidth_hz << " Hz amplifier (it must be below a tenth of it): set bearing.integrator to rk4";
  top.fail("bearing.integrator", os.str());
}

void read_bearing(ConfigNode& top, Scenario& s) {
  s.bearing = parse_bearing_params(top.child("bearing"));
  check_bearing_step(top, s);
  check_bearing_integrator(top, s);
}
void read_stepper(ConfigNode& top, Scenario& s) { s.stepper = parse_stepper_params(top.child("stepper")); }
void read_stage(ConfigNode& top, Scenario& s) { s.stage = parse_stage_params(top.child("stage")); }

// plant: {type: plugin, library: PATH (relative to the scenario), params:
// {...}, kind: NAME}. Reading loads nothing (a run directory's configuration
// can be read without running its code): load_scenario loaded the library
// once and wrote down its kind; make_plant loads it where it runs.
void read_plugin(ConfigNode& top, Scenario& s) {
  ConfigNode n = top.child("plant");
  n.required_text("type", {"plugin"});
  read_user_code_source(n, "library", s.plant_plugin);
  s.plant_name = n.required_text("kind");
  n.check_name("kind", s.plant_name);
  n.finish();
}

std::unique_ptr<PlantModel> make_bearing(const Scenario& s) { return std::make_unique<BearingPlant>(s.bearing); }
std::unique_ptr<PlantModel> make_stepper(const Scenario& s) { return std::make_unique<StepperPlant>(s.stepper); }
std::unique_ptr<PlantModel> make_stage(const Scenario& s) { return std::make_unique<StagePlant>(s.stage); }
std::unique_ptr<PlantModel> make_plugin(const Scenario& s) {
  auto model = make_plugin_plant(s.plant_plugin, s.file);
  // The library may have been rebuilt since the scenario was read.
  if (model->kind() != s.plant_name) {
    throw ConfigError(s.file + ": plant.library: " + s.plant_plugin.path + " makes a '" + model->kind() + "', the run's plant is '" +
                      s.plant_name + "'");
  }
  return model;
}

constexpr PlantKind kPlantKinds[] = {
    {PlantType::kBearing, "bearing", read_bearing, make_bearing},
    {PlantType::kStepper, "stepper", read_stepper, make_stepper},
    {PlantType::kStage, "stage", read_stage, make_stage},
    {PlantType::kPlugin, "plugin", read_plugin, make_plugin},
};

}  // namespace

void record_plugin_plant_kind(nlohmann::json& tree, const std::string& file) {
  if (!tree.contains("plant") || !tree["plant"].is_object()) return;
  const nlohmann::json plant = tree["plant"];
  ConfigNode n(&plant, file, "plant");
  if (n.text("type", "") != "plugin") return;  // the reader names what is wrong
  n.skip("kind");
  UserCodeSource source;
  read_user_code_source(n, "library", source);
  const std::string kind = make_plugin_plant(source, file)->kind();
  if (plant.contains("kind") && plant["kind"] != kind) {
    n.fail("kind", plant["kind"].dump() + ", but " + source.path + " makes a '" + kind + "'");
  }
  tree["plant"]["kind"] = kind;
}

const PlantKind& plant_kind(PlantType type) {
  for (const PlantKind& k : kPlantKinds) {
    if (k.type == type) return k;
  }
  throw std::logic_error("plant type missing from the registry");
}

std::vector<std::string> built_in_plant_names() {
  std::vector<std::string> names;
  for (const PlantKind& k : kPlantKinds) {
    if (k.type != PlantType::kPlugin) names.push_back(k.name);
  }
  return names;
}

const PlantKind& built_in_plant_kind(const std::string& name) {
  for (const PlantKind& k : kPlantKinds) {
    if (k.type != PlantType::kPlugin && name == k.name) return k;
  }
  throw std::logic_error("no built-in plant named " + name);
}

}  // namespace hilnet
