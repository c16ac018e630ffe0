#include "deploy/cli/model_command.h"

#include "analysis/mat_file.h"
#include "common/config_node.h"
#include "common/yaml_json.h"
#include "plant_server/bearing_config.h"
#include "plant_server/stage_config.h"
#include "plant_server/stepper_config.h"
#include "plant_server/linearize.h"

#include <nlohmann/json.hpp>

#include <fstream>

namespace hilnet {

namespace {

nlohmann::json rows(const Eigen::MatrixXd& M) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json r = nlohmann::json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) r.push_back(M(i, j));
    a.push_back(r);
  }
  return a;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

void write_mat_variable(MatFile& mat, const char* name, const Eigen::MatrixXd& M) {
  const Eigen::MatrixXd copy = M;  // column-major, as MATLAB
  mat.write_doubles(name, copy.data(), static_cast<std::size_t>(copy.rows()), static_cast<std::size_t>(copy.cols()));
}

}  // namespace

void write_linear_model(const ModelOptions& o) {
  if (o.plant != "bearing" && o.plant != "stepper" && o.plant != "stage") {
    throw ConfigError("hilnet model: unknown plant '" + o.plant + "' (known: bearing, stepper, stage)");
  }
  nlohmann::json section = nlohmann::json::object();
  for (const auto& kv : o.overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError("--set " + kv + ": expected key=value");
    std::string key = kv.substr(0, eq);
    if (key.rfind(o.plant + ".", 0) == 0) key = key.substr(o.plant.size() + 1);
    set_dotted(section, key, parse_scalar(kv.substr(eq + 1)));
  }
  std::unique_ptr<PlantModel> model;
  nlohmann::json left_out = nlohmann::json::array();
  if (o.plant == "stepper") {
    StepperParams p = parse_stepper_params(ConfigNode(&section, "--set", o.plant));
    // Coulomb friction has no derivative at rest: the linear model leaves it
    // out, as (7.14) does (it enters as a disturbance like -F1).
    p.friction.coulomb_n = 0.0;
    left_out.push_back("coulomb_friction");
    model = std::make_unique<StepperPlant>(p);
  } else if (o.plant == "stage") {
    StageParams p = parse_stage_params(ConfigNode(&section, "--set", o.plant));
    // The disturbances are inputs of their own, not part of the linear model.
    p.acoustic_force_std_n = p.acoustic_torque_std_n_m = p.cable_preload_x_n = p.cable_preload_y_n = 0.0;
    left_out.push_back("acoustic_noise");
    left_out.push_back("cable_preload");
    model = std::make_unique<StagePlant>(p);
  } else {
    model = std::make_unique<BearingPlant>(parse_bearing_params(ConfigNode(&section, "--set", o.plant)));
  }
  const PlantModel& plant = *model;
  const LinearModel lin = linearize_at_operating_point(plant);
  StateVector x0{};
  plant.initial_state(x0);
  const PlantDescriptor d = plant.descriptor(o.plant, 1.0);
  if (ends_with(o.out_path, ".json")) {
    nlohmann::json j = {{"plant", o.plant},
                        {"A", rows(lin.A)}, {"B", rows(lin.B)}, {"C", rows(lin.C)}, {"D", rows(lin.D)},
                        {"Ts", 0.0},
                        {"states", lin.states}, {"inputs", lin.inputs}, {"outputs", lin.outputs},
                        {"left_out", left_out}};
    nlohmann::json xop = nlohmann::json::array(), uop = nlohmann::json::array();
    for (std::size_t i = 0; i < plant.state_size(); ++i) xop.push_back(x0[i]);
    for (const auto& c : d.commands) uop.push_back(c.operating_value);
    j["operating_point"] = {{"x", xop}, {"u", uop}};
    std::ofstream out(o.out_path);
    if (!out) throw std::runtime_error("cannot write " + o.out_path);
    out << j.dump(2) << "\n";
  } else if (ends_with(o.out_path, ".mat")) {
    MatFile mat(o.out_path, MatFile::Compression::kNone);
    write_mat_variable(mat, "A", lin.A);
    write_mat_variable(mat, "B", lin.B);
    write_mat_variable(mat, "C", lin.C);
    write_mat_variable(mat, "D", lin.D);
    write_mat_variable(mat, "Ts", Eigen::MatrixXd::Zero(1, 1));
    mat.write_strings("states", lin.states);
    mat.write_strings("inputs", lin.inputs);
    mat.write_strings("outputs", lin.outputs);
  } else {
    throw ConfigError("--out " + o.out_path + ": the file must end in .json or .mat");
  }
}

}  // namespace hilnet
