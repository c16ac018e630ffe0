// The controller's roles over its samples: what the client loop does with the
// law and the command in each (controller_client/role_machine.h).
#include "controller_client/role_machine.h"

#include <gtest/gtest.h>

#include <cstddef>

namespace hilnet {
namespace {

constexpr LawTraits kBackCalculates{true, true};  // lead-lag: conditions its integral on the applied values
constexpr LawTraits kMatchesOnce{false, true};     // sliding: initialised from the applied values at take-over
constexpr bool kOurs = true, kTheirs = false;
// A cold activation's law: the role machine only asks whether there is one.
ControllerCore* const kSomeFreshLaw = reinterpret_cast<ControllerCore*>(alignof(std::max_align_t));

RoleChange to(ControllerRole role, bool only_if_active = false) {
  RoleChange c;
  c.role = role;
  c.only_if_active = only_if_active;
  return c;
}

TEST(RoleMachine, AnActiveControllerInitialisesOnceThenStepsAndPublishes) {
  RoleMachine r(ControllerRole::kActive, true);
  r.new_sample();
  SamplePlan p = r.plan(kTheirs, false, kBackCalculates);
  EXPECT_TRUE(p.compute);
  EXPECT_EQ(p.prepare, LawPreparation::kInitialize);
  EXPECT_TRUE(p.publish);
  EXPECT_TRUE(p.drives);
  EXPECT_FALSE(p.takeover);
  r.new_sample();
  p = r.plan(kOurs, true, kBackCalculates);
  EXPECT_EQ(p.prepare, LawPreparation::kNone);
  EXPECT_TRUE(p.publish);
}

TEST(RoleMachine, AShadowWithoutBumplessWaitsAndStartsFromRestAtTheSwap) {
  RoleMachine r(ControllerRole::kShadow, false);
  r.new_sample();
  EXPECT_FALSE(r.plan(kTheirs, true, kBackCalculates).compute);
  r.new_sample();
  ASSERT_TRUE(r.change(to(ControllerRole::kActive)));
  const SamplePlan p = r.plan(kTheirs, true, kBackCalculates);
  EXPECT_TRUE(p.compute);
  EXPECT_EQ(p.prepare, LawPreparation::kNone);  // as constructed: from rest
  EXPECT_TRUE(p.takeover);
  EXPECT_FALSE(p.blend_from_applied);
  EXPECT_TRUE(p.publish);
}

TEST(RoleMachine, ABumplessShadowTracksTheAppliedValuesSilentlyAndTakesOverWarm) {
  RoleMachine r(ControllerRole::kShadow, true);
  r.new_sample();
  EXPECT_EQ(r.plan(kTheirs, true, kBackCalculates).prepare, LawPreparation::kInitialize);
  r.new_sample();
  SamplePlan p = r.plan(kTheirs, true, kBackCalculates);
  EXPECT_EQ(p.prepare, LawPreparation::kTrackApplied);
  EXPECT_FALSE(p.publish);
  EXPECT_FALSE(p.drives);
  r.new_sample();
  ASSERT_TRUE(r.change(to(ControllerRole::kActive)));
  p = r.plan(kTheirs, true, kBackCalculates);
  EXPECT_EQ(p.prepare, LawPreparation::kTrackApplied);  // continues the owner's loop
  EXPECT_TRUE(p.takeover);
  EXPECT_FALSE(p.blend_from_applied);  // back-calculated already
  EXPECT_TRUE(p.publish);
}

TEST(RoleMachine, AColdActivationOfABumplessShadowTakesOverAsOneWithoutBumpless) {
  for (const LawTraits law : {kBackCalculates, kMatchesOnce}) {
    RoleMachine r(ControllerRole::kShadow, true);
    r.new_sample();
    r.plan(kTheirs, true, law);
    r.new_sample();
    RoleChange cold = to(ControllerRole::kActive);
    cold.fresh = kSomeFreshLaw;
    ASSERT_TRUE(r.change(cold));
    const SamplePlan p = r.plan(kTheirs, true, law);
    EXPECT_EQ(p.prepare, LawPreparation::kNone);  // the fresh law as constructed, nothing matched or tracked
    EXPECT_FALSE(p.blend_from_applied);
    EXPECT_TRUE(p.takeover);
    EXPECT_TRUE(p.publish);
    // Asked again while active, it changes nothing: the loop hands the law back.
    r.new_sample();
    EXPECT_FALSE(r.change(cold));
    EXPECT_FALSE(r.plan(kOurs, true, law).takeover);
  }
}

TEST(RoleMachine, ALawThatCannotBackCalculateMatchesTheAppliedValuesAndBlends) {
  RoleMachine r(ControllerRole::kShadow, true);
  r.new_sample();
  r.plan(kTheirs, true, kMatchesOnce);
  r.new_sample();
  EXPECT_EQ(r.plan(kTheirs, true, kMatchesOnce).prepare, LawPreparation::kNone);  // a shadow: warm on the measurements
  r.new_sample();
  ASSERT_TRUE(r.change(to(ControllerRole::kActive)));
  const SamplePlan p = r.plan(kTheirs, true, kMatchesOnce);
  EXPECT_EQ(p.prepare, LawPreparation::kInitialize);
  EXPECT_TRUE(p.blend_from_applied);
}

TEST(RoleMachine, TheOneHandingOverIsSilentAtTheSwapSampleOnly) {
  RoleMachine r(ControllerRole::kActive, true);
  r.new_sample();
  r.plan(kOurs, true, kBackCalculates);
  r.new_sample();
  ASSERT_TRUE(r.change(to(ControllerRole::kStandby)));
  EXPECT_TRUE(r.changed_this_sample());
  EXPECT_FALSE(r.plan(kOurs, true, kBackCalculates).publish);
  r.new_sample();
  EXPECT_FALSE(r.changed_this_sample());
  const SamplePlan p = r.plan(kTheirs, true, kBackCalculates);
  EXPECT_TRUE(p.publish);  // a standby publishes (weaker) every sample
  EXPECT_FALSE(p.drives);
  EXPECT_EQ(p.prepare, LawPreparation::kTrackApplied);
}

TEST(RoleMachine, AStandbySteersWhileThePlantTakesItsCommandsAndShowsAsActive) {
  RoleMachine r(ControllerRole::kStandby, true);
  r.new_sample();
  r.plan(kTheirs, true, kBackCalculates);
  EXPECT_EQ(r.shown_role(), ControllerRole::kStandby);
  r.new_sample();
  SamplePlan p = r.plan(kOurs, true, kBackCalculates);  // failover: the plant took ours
  EXPECT_TRUE(p.takeover);
  EXPECT_TRUE(p.drives);
  EXPECT_EQ(r.shown_role(), ControllerRole::kActive);
  EXPECT_EQ(r.role(), ControllerRole::kStandby);
  r.new_sample();
  p = r.plan(kOurs, true, kBackCalculates);
  EXPECT_FALSE(p.takeover);  // once
  r.new_sample();
  p = r.plan(kTheirs, true, kBackCalculates);  // the owner is back
  EXPECT_FALSE(p.drives);
  EXPECT_EQ(r.shown_role(), ControllerRole::kStandby);
}

TEST(RoleMachine, ChangesThatChangeNothingAreIgnored) {
  RoleMachine r(ControllerRole::kStandby, true);
  r.new_sample();
  EXPECT_FALSE(r.change(to(ControllerRole::kStandby)));
  EXPECT_FALSE(r.change(to(ControllerRole::kShadow, true)));  // only from active
  EXPECT_FALSE(r.changed_this_sample());
  EXPECT_TRUE(r.change(to(ControllerRole::kExiting)));
  EXPECT_EQ(r.role(), ControllerRole::kExiting);
}

}  // namespace
}  // namespace hilnet
