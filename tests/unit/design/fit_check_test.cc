// A controller refuses a plant whose descriptor it does not fit, naming the
// mismatch: another plant, channel counts, sample rate, units.
#include "controller_client/controller_core.h"
#include "plant_server/bearing_plant.h"
#include "plant_server/stepper_plant.h"

#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>

namespace hilnet {
namespace {

std::string refusal(const ControllerSettings& s, const PlantDescriptor& d) {
  try {
    ControllerCore core(s, d);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(FitCheck, BearingControllerRefusesWhatItDoesNotFit) {
  const ControllerSettings lead_lag;  // (3.12) at 5 kHz
  const PlantDescriptor bearing = BearingPlant{BearingParams{}}.descriptor("bearing", 5000.0);
  EXPECT_EQ(refusal(lead_lag, bearing), "");

  const PlantDescriptor stepper = StepperPlant{StepperParams{}}.descriptor("stepper", 5000.0);
  EXPECT_NE(refusal(lead_lag, stepper).find("plant is 'stepper'"), std::string::npos);

  PlantDescriptor rate = bearing;
  rate.sample_rate_hz = 4000.0;
  EXPECT_NE(refusal(lead_lag, rate).find("plant samples at 4000"), std::string::npos) << refusal(lead_lag, rate);

  PlantDescriptor three = bearing;
  three.commands.push_back(three.commands[0]);
  EXPECT_NE(refusal(lead_lag, three).find("expected 2 command channels, plant has 3"), std::string::npos);

  PlantDescriptor volts = bearing;
  volts.commands[1].unit = "V";
  EXPECT_NE(refusal(lead_lag, volts).find("unit is 'V', expected 'A'"), std::string::npos);

  PlantDescriptor microns = bearing;
  microns.measurements[0].unit = "um";
  EXPECT_NE(refusal(lead_lag, microns).find("unit is 'um', expected 'm'"), std::string::npos);
}

TEST(FitCheck, StepperControllersRefuseTheBearing) {
  ControllerSettings mimo;
  mimo.type = "mimo_lead_lag";
  mimo.sample_rate_hz = 5000.0;
  mimo.mimo.output_transform = {{0, 1}, {-1, 1}};
  mimo.mimo.input_transform = {{1, 0}, {0, 1}};
  mimo.mimo.loops.assign(2, LeadLagParams{});
  mimo.mimo.reference_channel = 1;
  const PlantDescriptor bearing = BearingPlant{BearingParams{}}.descriptor("bearing", 5000.0);
  // The bearing has one measurement: T0's two columns do not fit it.
  EXPECT_NE(refusal(mimo, bearing).find("output_transform rows need 1 columns"), std::string::npos) << refusal(mimo, bearing);
}

}  // namespace
}  // namespace hilnet
