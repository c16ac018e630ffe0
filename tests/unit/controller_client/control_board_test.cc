// The lock-free hand-over between a controller's control thread and its loop.
#include "controller_client/control_board.h"

#include <gtest/gtest.h>

using namespace hilnet;

TEST(ControlBoard, RoleChangesComeDueInSampleOrderWhateverOrderTheyWerePosted) {
  ControlBoard b(ControllerRole::kShadow);
  ASSERT_TRUE(b.post_role_change({300, ControllerRole::kStandby, false}));
  ASSERT_TRUE(b.post_role_change({100, ControllerRole::kActive, false}));
  RoleChange c;
  EXPECT_FALSE(b.take_due_role_change(99, c));  // nothing due before its sample
  ASSERT_TRUE(b.take_due_role_change(100, c));
  EXPECT_EQ(c.at_seq, 100u);
  EXPECT_EQ(c.role, ControllerRole::kActive);
  EXPECT_FALSE(b.take_due_role_change(299, c));
  ASSERT_TRUE(b.take_due_role_change(1000, c));  // a late loop still gets it
  EXPECT_EQ(c.role, ControllerRole::kStandby);
  EXPECT_FALSE(b.take_due_role_change(1000, c));
}

TEST(ControlBoard, RefusesRoleChangesWhenEverySlotIsTaken) {
  ControlBoard b(ControllerRole::kActive);
  int posted = 0;
  while (b.post_role_change({static_cast<uint64_t>(posted), ControllerRole::kStandby, false}) && posted < 1000) ++posted;
  EXPECT_EQ(posted, 64);
  RoleChange c;
  ASSERT_TRUE(b.take_due_role_change(0, c));
  EXPECT_TRUE(b.post_role_change({5, ControllerRole::kShadow, false}));  // a freed slot is reused
}

TEST(ControlBoard, NewParametersAreTakenOnceAndTheOldOnesHandedBack) {
  ControlBoard b(ControllerRole::kActive);
  auto* current = reinterpret_cast<ControllerCore*>(0x1000);
  auto* next = reinterpret_cast<ControllerCore*>(0x2000);
  EXPECT_EQ(b.take_posted(0), nullptr);  // nothing posted
  EXPECT_EQ(b.take_retired(), nullptr);
  ASSERT_TRUE(b.post_core(next));
  EXPECT_FALSE(b.post_core(next));  // one at a time
  EXPECT_EQ(b.take_posted(0), next);
  // The old core is not the control thread's to delete until the loop is
  // done with it (the new one reads its state first): a crash in CI, when it was.
  EXPECT_EQ(b.take_retired(), nullptr);
  b.retire(current);
  EXPECT_EQ(b.take_retired(), current);
  EXPECT_EQ(b.take_posted(1), nullptr);
}

TEST(ControlBoard, ScheduledParametersWaitForTheirSample) {
  ControlBoard b(ControllerRole::kActive);
  auto* next = reinterpret_cast<ControllerCore*>(0x2000);
  ASSERT_TRUE(b.post_core(next, 2500));
  EXPECT_TRUE(b.core_pending());
  EXPECT_EQ(b.take_posted(2499), nullptr);
  EXPECT_EQ(b.take_posted(2500), next);
  EXPECT_FALSE(b.core_pending());
}

TEST(ControlBoard, StepWindowKeepsTheLatestSteps) {
  ControlBoard b(ControllerRole::kActive);
  for (int i = 0; i < 1500; ++i) b.note_step(i);
  EXPECT_EQ(b.steps.load(), 1500u);
  EXPECT_EQ(b.step_ns(1499 % ControlBoard::kStepWindow), 1499);
  EXPECT_EQ(b.step_ns(0), 1024);  // overwritten by the 1025th
}
