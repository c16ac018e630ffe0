// A controller's role over its samples as one state machine, in the spirit of
// ros2_control's lifecycle: the role it is in (active, standby, shadow,
// exiting), whether a standby is steering the plant, whether its law has
// state yet, and per sample what the loop does with the law and the command.
// The client loop asks it and does what the plan says. Real-time safe.
#pragma once

#include "controller_client/control_board.h"
#include "transport/domain_types.h"

namespace hilnet {

// How the law's state is brought in line before it steps on a sample.
enum class LawPreparation {
  kNone,
  kInitialize,    // from the applied values (first sample, or a take-over that matches them)
  kTrackApplied,  // back-calculation onto what another controller's commands did
};

// What a law can do with the applied values (ControlLaw: conditions_on_applied,
// initializes_from_applied).
struct LawTraits {
  bool conditions_on_applied = false;
  bool initializes_from_applied = false;
};

struct SamplePlan {
  bool compute = true;  // false: a shadow without bumpless waits as constructed
  LawPreparation prepare = LawPreparation::kNone;
  bool takeover = false;            // this sample takes control: counted
  bool blend_from_applied = false;  // start the output blend from the applied values
  bool drives = false;              // the plant takes these commands: the blend applies
  bool publish = false;
};

class RoleMachine {
 public:
  RoleMachine(ControllerRole initial, bool bumpless) noexcept : role_(initial), bumpless_(bumpless) {}

  ControllerRole role() const noexcept { return role_; }
  // What the control thread and the stats see: a steering standby is active.
  ControllerRole shown_role() const noexcept { return steering_ ? ControllerRole::kActive : role_; }

  // Starts a sample: the changes and plan below are this sample's.
  void new_sample() noexcept { silent_ = takeover_ = changed_ = cold_ = false; }
  // A role change due at this sample; false when it changes nothing.
  bool change(const RoleChange& c) noexcept;
  bool changed_this_sample() const noexcept { return changed_; }

  // The plan for this sample, given whose commands the plant applies now
  // (`in_control`: ours; `applied_by_someone`: anyone's) and the law's traits.
  SamplePlan plan(bool in_control, bool applied_by_someone, const LawTraits& law) noexcept;

 private:
  ControllerRole role_;
  bool bumpless_;
  bool steering_ = false;     // a standby whose commands the plant takes (the owner died or stalled)
  bool initialized_ = false;  // the law has been brought in line once
  bool silent_ = false;       // handing over at this sample: the new owner answers it alone
  bool takeover_ = false;
  bool cold_ = false;  // this sample's takeover is without bumpless transfer (RoleChange::fresh)
  bool changed_ = false;
};

}  // namespace hilnet
