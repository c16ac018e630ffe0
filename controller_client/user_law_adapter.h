// A user's law (controller_client/user_law.h) behind the ControlLaw interface
// the loop drives: counts to SI, the reference, clamping to the plant's
// limits, and a failure instead of an exception on the real-time path.
#pragma once

#include "common/reference.h"
#include "controller_client/control_law.h"
#include "controller_client/controller_core.h"
#include "controller_client/user_law.h"

#include <array>
#include <memory>
#include <string>

namespace hilnet {

// What a user's law is told about the plant it is designed against.
UserLawContext user_law_context(const PlantDescriptor& plant, const ReferenceSettings& reference);

class UserLawAdapter final : public ControlLaw {
 public:
  UserLawAdapter(std::unique_ptr<UserLaw> law, const ReferenceSettings& reference, const PlantDescriptor& plant);
  // The user's code may allocate or take time (Python): these are real-time
  // safe only as far as the law is.
  void step(const Measurement& m, Command& out) noexcept override;
  void initialize_bumpless(const Measurement& m) noexcept override;
  bool continue_from(const ControlLaw& previous) noexcept override;
  const std::string& failure() const noexcept override { return failure_; }

 private:
  const UserLawSample& sample(const Measurement& m) noexcept;

  std::unique_ptr<UserLaw> law_;
  ReferenceSettings reference_;
  ChannelScaling scaling_;
  std::vector<std::string> command_names_;
  std::size_t references_;
  std::array<double, kMaxChannels> y_{}, applied_{}, u_{};
  std::array<double, kMaxReferences> r_{};
  UserLawSample sample_;
  std::string failure_;
};

}  // namespace hilnet
