// The controller process's computation, free of any transport: raw counts in,
// SI commands out. The client loop and the in-process mode both call it.
#pragma once

#include "controller_client/feedback_linearization.h"
#include "controller_client/lead_lag.h"
#include "controller_client/reference.h"
#include "controller_client/sliding_control.h"
#include "transport/domain_types.h"

#include <memory>
#include <string>

namespace hilnet {

struct ControllerSettings {
  std::string name = "leadlag_3_12";
  std::string type = "lead_lag";     // lead_lag | feedback_linearization | sliding
  std::string file;                  // where it came from, for messages
  double sample_rate_hz = 5000.0;    // the rate the design is for
  LeadLagParams lead_lag;
  BearingModel model;                // feedback_linearization: the controller's plant model
  SlidingParams sliding;             // sliding
  ReferenceSettings reference;
  uint32_t controller_id = 1;
};

// Runs the bearing's controller on converter values. The lead-lag acts on the
// position error in A/D volts, as on the thesis's DSP. Its output is
// - lead_lag: D/A volts of a differential drive, i1 = I - di, i2 = I + di
//   (thesis (3.2)), di = volts * A per V;
// - feedback_linearization: the acceleration v of the linearised double
//   integrator, turned into one coil's current by (4.9).
// - sliding: the sliding controller of ch. 5, on the position in metres.
// Currents are held within the command channels' limits, as a D/A saturates.
class ControllerCore {
 public:
  // Not real-time safe: checks that the controller fits the plant's descriptor
  // and throws std::invalid_argument naming the mismatch.
  ControllerCore(const ControllerSettings& settings, const PlantDescriptor& plant);

  // Real-time safe: one controller step answering m.
  void step(const Measurement& m, Command& out) noexcept;
  // Real-time safe: take over bumplessly from what the plant applies now (from
  // rest when no controller has commanded the plant yet).
  void initialize_bumpless(const Measurement& m) noexcept;

 private:
  ControllerSettings settings_;
  std::unique_ptr<SisoController> controller_;
  std::unique_ptr<FeedbackLinearization> linearization_;  // null for lead_lag
  std::unique_ptr<SlidingController> sliding_;             // sliding only
  double current_min_a_, current_max_a_;
  double adc_volts_per_count_;
  double adc_volts_per_m_;
  double dac_a_per_v_;
  double bias_a_;
};

}  // namespace hilnet
