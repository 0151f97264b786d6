// The single support standing on a tread and the time at a fraction of it: what places a push
// "at mid single support on the third tread" (issue 22 §3) on the plan's clock.
#include "stabilizer/TreadSupport.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace stairlab {
namespace {

constexpr double kTimeTol = 1e-12;

TEST(TreadSupport, BothFeetPerTreadStandsOnTreadKFirstAtStep2K) {
  const StairGeometry stairs;  // the paper's five treads
  const GaitConfig gait;       // 0.6 s initial double support, then 1.4 s single + 0.2 s double per step
  const FootstepPlan plan = makeStairPlan(stairs, gait);
  ASSERT_EQ(plan.numSteps(), 10);
  EXPECT_EQ(firstStepStandingOn(plan, 0), 1);  // the first swing stands on the ground
  for (int k = 1; k <= 5; ++k) EXPECT_EQ(firstStepStandingOn(plan, k), 2 * k) << "tread " << k;
  EXPECT_EQ(firstStepStandingOn(plan, 6), 0);  // no sixth tread
  EXPECT_EQ(firstStepStandingOn(plan, -1), 0);
  // Mid single support on the third tread: step 6 lifts off at 0.6 + 5 x 1.6 = 8.6 s.
  EXPECT_NEAR(singleSupportTime(plan, 6, 0.0), 8.6, kTimeTol);
  EXPECT_NEAR(singleSupportTime(plan, 6, 0.5), 9.3, kTimeTol);
  EXPECT_NEAR(singleSupportTime(plan, 6, 1.0), 10.0, kTimeTol);
  // The stance of that single support is on tread 3, at the time the plan itself reports.
  const GaitPhase phase = phaseAt(plan, singleSupportTime(plan, 6, 0.5));
  EXPECT_EQ(phase.kind, PhaseKind::kSingleSupport);
  EXPECT_EQ(phase.step, 6);
  EXPECT_NEAR(phase.progress, 0.5, 1e-9);
  EXPECT_EQ(plan.contacts[phase.support_contact].surface_id, 3);
}

TEST(TreadSupport, OneFootPerTreadStandsOnTreadKAtStepKPlusOne) {
  StairGeometry stairs;
  stairs.step_height_m = 0.1;  // two rises per swing stay below the apex
  GaitConfig gait;
  gait.stair_mode = StairMode::kOneFootPerTread;
  gait.single_support_s = 1.0;
  gait.double_support_s = 0.5;
  const FootstepPlan plan = makeStairPlan(stairs, gait);
  for (int k = 1; k <= 5; ++k) EXPECT_EQ(firstStepStandingOn(plan, k), k + 1) << "tread " << k;
  // Step 4 lifts off at 0.6 + 3 x 1.5 = 5.1 s; a quarter of its 1 s single support later: 5.35 s.
  EXPECT_NEAR(singleSupportTime(plan, 4, 0.25), 5.35, kTimeTol);
}

TEST(TreadSupport, PhaseIsClampedAndStepsOutsideThePlanThrow) {
  const FootstepPlan plan = makeStairPlan(StairGeometry{}, GaitConfig{});
  EXPECT_NEAR(singleSupportTime(plan, 1, -0.5), 0.6, kTimeTol);
  EXPECT_NEAR(singleSupportTime(plan, 1, 2.0), 2.0, kTimeTol);
  EXPECT_THROW(singleSupportTime(plan, 0, 0.5), std::invalid_argument);
  EXPECT_THROW(singleSupportTime(plan, 11, 0.5), std::invalid_argument);
  const FootstepPlan stand = makeStandPlan(GaitConfig{});
  EXPECT_EQ(firstStepStandingOn(stand, 0), 0);  // a stand has no single support
  EXPECT_THROW(singleSupportTime(stand, 1, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace stairlab
