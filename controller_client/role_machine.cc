#include "controller_client/role_machine.h"

namespace hilnet {

bool RoleMachine::change(const RoleChange& c) noexcept {
  if (c.role == role_ || (c.only_if_active && role_ != ControllerRole::kActive)) return false;
  // The one handing over stays silent at the swap sample, so the sample is
  // answered by the new controller alone (deterministic in lockstep).
  if (role_ == ControllerRole::kActive) silent_ = true;
  takeover_ = takeover_ || c.role == ControllerRole::kActive;
  cold_ = cold_ || (c.role == ControllerRole::kActive && c.fresh != nullptr);
  role_ = c.role;
  steering_ = false;
  changed_ = true;
  return true;
}

SamplePlan RoleMachine::plan(bool in_control, bool applied_by_someone, const LawTraits& law) noexcept {
  // A standby steers while the plant takes its commands (the active one died,
  // or stalled for safety.failover_after_samples) and goes back to tracking
  // when the plant takes another controller's commands again.
  if (role_ == ControllerRole::kStandby && in_control != steering_) {
    takeover_ = takeover_ || in_control;
    steering_ = in_control;
  }
  SamplePlan p;
  // Without bumpless a shadow stays as constructed and starts from rest when
  // it takes over.
  if (role_ == ControllerRole::kShadow && !bumpless_) {
    p.compute = false;
    return p;
  }
  // A standby publishes, so it tracks the applied values every sample. A
  // bumpless shadow computes warm on every sample; a law that can also
  // conditions its state on the applied values as it goes (back-calculation),
  // so that taking over it continues where the owner's loop was.
  // A cold activation takes over as a controller without bumpless does.
  const bool bumpless = bumpless_ && !cold_;
  const bool someone_else_in_control = !in_control && applied_by_someone;
  const bool tracking = someone_else_in_control && initialized_ &&
                        (role_ == ControllerRole::kStandby ||
                         (role_ == ControllerRole::kShadow && law.conditions_on_applied) ||
                         (takeover_ && bumpless && law.conditions_on_applied));
  const bool match_applied =
      takeover_ && bumpless && !in_control && !law.conditions_on_applied && law.initializes_from_applied;
  const bool cold_start = takeover_ && !bumpless;
  if ((!initialized_ && !cold_start) || match_applied) {
    p.prepare = LawPreparation::kInitialize;
  } else if (tracking) {
    p.prepare = LawPreparation::kTrackApplied;
  }
  initialized_ = true;
  p.takeover = takeover_;
  // A law conditioned on the applied values continues the owner's loop
  // already; blending would hold it to the last sample's currents.
  p.blend_from_applied = takeover_ && bumpless && !law.conditions_on_applied;
  p.drives = role_ == ControllerRole::kActive || steering_;
  p.publish = role_ != ControllerRole::kShadow && !silent_;
  return p;
}

}  // namespace hilnet
