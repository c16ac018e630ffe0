// `hilnet model PLANT --linearize --out FILE`: what we emulate, as a linear model
// for MATLAB/Octave/python-control. Not real-time safe.
#pragma once

#include <string>
#include <vector>

namespace hilnet {

struct ModelOptions {
  std::string plant = "bearing";
  std::vector<std::string> overrides;  // key=value in the plant's section (a "bearing." prefix is allowed)
  std::string out_path;                // .json or .mat
};

// Writes the continuous-time linearisation at the operating point: inputs the
// actuator commands in SI, outputs the measured quantities in SI before
// quantisation, every modelled state. Throws ConfigError / std::runtime_error.
void write_linear_model(const ModelOptions& options);

}  // namespace hilnet
