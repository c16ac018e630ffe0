// The bearing's control laws on converter values. The lead-lag acts on the
// position error in A/D volts, as on the thesis's DSP. Its output is
// - lead_lag: D/A volts of a differential drive, i1 = I - di, i2 = I + di
//   (thesis (3.2)), di = volts * A per V;
// - feedback_linearization: the acceleration v of the linearised double
//   integrator, turned into one coil's current by (4.9).
// - sliding: the sliding controller of ch. 5, on the position in metres.
// Currents are held within the command channels' limits, as a D/A saturates.
#pragma once

#include "common/reference.h"
#include "controller_client/control_law.h"
#include "controller_client/feedback_linearization.h"
#include "controller_client/lead_lag.h"
#include "controller_client/sliding_control.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>

namespace hilnet {

struct BearingControlSettings {
  std::string type = "lead_lag";  // lead_lag | feedback_linearization | sliding
  LeadLagParams lead_lag;
  BearingModel model;             // feedback_linearization: the controller's plant model
  SlidingParams sliding;          // sliding
};

class BearingControl final : public ControlLaw {
 public:
  // Not real-time safe: throws std::invalid_argument when the plant is not a bearing.
  BearingControl(const BearingControlSettings& s, const ReferenceSettings& reference, const PlantDescriptor& plant);
  void step(const Measurement& m, Command& out) noexcept override;
  void initialize_bumpless(const Measurement& m) noexcept override;
  bool initializes_from_applied() const noexcept override { return sliding_ == nullptr; }
  // Lead-lag and feedback linearisation: the integral is back-calculated from
  // the applied currents. Sliding control has nothing to correct (its state is
  // the measured positions and the boundary layer): its output is blended in.
  void track_applied(const Measurement& m) noexcept override;
  bool conditions_on_applied() const noexcept override { return sliding_ == nullptr; }
  bool continue_from(const ControlLaw& previous) noexcept override;

 private:
  // The controller's output (D/A volts, or the acceleration of (4.10)) that
  // the plant's applied currents stand for.
  double output_of_applied(const Measurement& m) const noexcept;

  // What this law produced for the last few samples, to compare with what the
  // plant applied for them, which arrives a sample or more later.
  struct Produced {
    uint64_t seq = kNoSeq;
    double output = 0.0;
  };
  static constexpr std::size_t kProduced = 32;
  std::array<Produced, kProduced> produced_{};
  uint64_t last_tracked_seq_ = kNoSeq;

  ReferenceSettings reference_;
  std::unique_ptr<SisoController> controller_;
  std::unique_ptr<FeedbackLinearization> linearization_;  // null for lead_lag
  std::unique_ptr<SlidingController> sliding_;             // sliding only
  double current_min_a_, current_max_a_;
  double adc_volts_per_count_;
  double adc_volts_per_m_;
  double dac_a_per_v_;
  double bias_a_;
};

// Throws std::invalid_argument "controller does not fit the plant: WHAT" unless ok.
void require_fit(bool ok, const std::string& what);

}  // namespace hilnet
