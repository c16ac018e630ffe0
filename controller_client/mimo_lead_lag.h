// A decoupling MIMO controller from generic pieces (thesis ch. 7, Fig. 7-8):
// a static output transform T0 (loops x measurements), one discrete lead-lag
// per loop (lead in the feedback path, unit DC gain, lag as P + I), and a
// static input transform Ti (commands x loops). The scenario's scalar
// reference drives one measurement channel; the loops' references are T0
// applied to that reference vector, so both loops of the stepper follow y2.
#pragma once

#include "common/reference.h"
#include "controller_client/control_law.h"
#include "controller_client/lead_lag.h"

#include <vector>

namespace hilnet {

struct MimoLeadLagParams {
  std::vector<std::vector<double>> output_transform;  // T0, loops x measurements
  std::vector<std::vector<double>> input_transform;   // Ti, commands x loops
  std::vector<LeadLagParams> loops;                   // SI in, loop units out
  std::size_t reference_channel = 0;                  // the measurement the reference drives
};

class MimoLeadLag final : public ControlLaw {
 public:
  // Not real-time safe: throws std::invalid_argument on dimension mismatches or
  // a singular Ti (bumpless transfer needs its inverse).
  MimoLeadLag(const MimoLeadLagParams& p, const ReferenceSettings& reference, const PlantDescriptor& plant);
  void step(const Measurement& m, Command& out) noexcept override;
  void initialize_bumpless(const Measurement& m) noexcept override;

 private:
  // The loops' references and measurements (T0 applied); returns the scalar reference.
  double loop_signals(const Measurement& m, double t, std::array<double, kMaxChannels>& r,
                      std::array<double, kMaxChannels>& y) const noexcept;

  MimoLeadLagParams p_;
  ReferenceSettings reference_;
  ChannelScaling scaling_;
  std::vector<LeadLag> loops_;
  std::vector<std::vector<double>> input_inverse_;  // Ti^-1, for bumpless transfer
};

}  // namespace hilnet
