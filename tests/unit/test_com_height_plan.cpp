// CoM height reference over a footstep plan (the paper's delayed CoM lift, Sec. IV-B).
#include <cmath>

#include <gtest/gtest.h>

#include "stabilizer/ComHeightPlan.h"

namespace stairlab {
namespace {

constexpr double kHeight_m = 0.78;

TEST(ComHeightPlan, DefaultsAndFieldList) {
  ComLiftConfig c;
  EXPECT_EQ(c.com_lift_before_s, 0.3);
  EXPECT_EQ(c.com_lift_after_s, 0.6);
  int fields = 0;
  visitFields(c, [&](const char*, double&, const FieldInfo&) { ++fields; });
  EXPECT_EQ(fields, 2);
}

// Airbus plan (both feet per tread): the weight moves up once per tread, in the double support
// after the first foot lands on it; five treads give five lifts of one rise each.
TEST(ComHeightPlan, OneLiftPerTreadCentredOnTheWeightMovingDoubleSupport) {
  const FootstepPlan plan = makeStairPlan(StairGeometry{}, GaitConfig{});
  const ComLiftConfig config;
  const ComHeightPlan h = makeComHeightPlan(plan, kHeight_m, config);
  ASSERT_EQ(h.lifts.size(), 5u);
  for (const auto& lift : h.lifts) {
    EXPECT_NEAR(lift.delta_z_m, 0.185, 1e-12);
    // Window = 0.3 s before + 0.2 s double support + 0.6 s after.
    EXPECT_NEAR(lift.end_s - lift.start_s, 0.3 + 0.2 + 0.6, 1e-12);
    const GaitPhase ds = phaseAt(plan, lift.start_s + 0.3 + 0.1);
    EXPECT_EQ(ds.kind, PhaseKind::kDoubleSupport);
  }
  EXPECT_NEAR(comHeightAt(h, 0.0).height_W_m, kHeight_m, 1e-12);
  EXPECT_NEAR(comHeightAt(h, plan.duration_s()).height_W_m, 5 * 0.185 + kHeight_m, 1e-12);
}

// Delayed: when the weight-moving double support ends, less than half of the rise is done; the
// window's midpoint (half the rise, by symmetry of the quintic) lies in the next single support.
TEST(ComHeightPlan, LiftIsDelayedPastTheDoubleSupport) {
  const FootstepPlan plan = makeStairPlan(StairGeometry{}, GaitConfig{});
  const ComHeightPlan h = makeComHeightPlan(plan, kHeight_m, ComLiftConfig{});
  const ComLiftWindow& lift = h.lifts.front();
  const double ds_end = lift.start_s + 0.3 + 0.2;
  const double at_ds_end = comHeightAt(h, ds_end).height_W_m - kHeight_m;
  EXPECT_LT(at_ds_end, 0.5 * lift.delta_z_m);
  const double mid = 0.5 * (lift.start_s + lift.end_s);
  EXPECT_GT(mid, ds_end);
  EXPECT_NEAR(comHeightAt(h, mid).height_W_m - kHeight_m, 0.5 * lift.delta_z_m, 1e-12);
}

// Velocity and acceleration are the derivatives of the height (central differences, h = 1e-5 s:
// truncation ~ h^2 |d^3z| ~ 1e-8, round-off ~ eps |z| / h ~ 1e-10), and all three are continuous
// at the window edges (zero velocity and acceleration there).
TEST(ComHeightPlan, DerivativesMatchFiniteDifferencesAndVanishAtTheEdges) {
  const FootstepPlan plan = makeStairPlan(StairGeometry{}, GaitConfig{});
  const ComHeightPlan h = makeComHeightPlan(plan, kHeight_m, ComLiftConfig{});
  const double dt = 1e-5;
  for (double t = 0.01; t < plan.duration_s(); t += 0.0137) {
    const ComHeightReference r = comHeightAt(h, t);
    const double v = (comHeightAt(h, t + dt).height_W_m - comHeightAt(h, t - dt).height_W_m) / (2 * dt);
    const double a = (comHeightAt(h, t + dt).velocity_mps - comHeightAt(h, t - dt).velocity_mps) / (2 * dt);
    EXPECT_NEAR(r.velocity_mps, v, 1e-6) << t;
    EXPECT_NEAR(r.acceleration_mps2, a, 1e-5) << t;
  }
  for (const auto& lift : h.lifts)
    for (double edge : {lift.start_s, lift.end_s}) {
      EXPECT_NEAR(comHeightAt(h, edge).velocity_mps, 0.0, 1e-12);
      EXPECT_NEAR(comHeightAt(h, edge).acceleration_mps2, 0.0, 1e-12);
    }
}

// One foot per tread with the earlier window (1.0 s before, 0.8 s after): a lift every 1.6 s, each
// window 2.0 s long, so consecutive windows overlap;
// the lifts add: the height is the sum of each window's smoothstep and its derivative the sum of
// theirs (a finite difference of the height within 1e-6 m/s), ending one rise per tread higher.
TEST(ComHeightPlan, OverlappingLiftsAdd) {
  GaitConfig gait;
  gait.stair_mode = StairMode::kOneFootPerTread;
  StairGeometry stairs;
  stairs.step_height_m = 0.10;
  const FootstepPlan plan = makeStairPlan(stairs, gait);
  ComLiftConfig earlier;
  earlier.com_lift_before_s = 1.0;
  earlier.com_lift_after_s = 0.8;
  const ComHeightPlan h = makeComHeightPlan(plan, kHeight_m, earlier);
  ASSERT_GE(h.lifts.size(), 2u);
  ASSERT_LT(h.lifts[1].start_s, h.lifts[0].end_s);  // they overlap
  const double t = 0.5 * (h.lifts[1].start_s + h.lifts[0].end_s);
  double expected = h.initial_surface_z_m + kHeight_m;
  for (int k = 0; k < 2; ++k) {
    const double u = (t - h.lifts[k].start_s) / (h.lifts[k].end_s - h.lifts[k].start_s);
    expected += h.lifts[k].delta_z_m * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  }
  EXPECT_NEAR(comHeightAt(h, t).height_W_m, expected, 1e-12);
  const double dt = 1e-6;
  EXPECT_NEAR(comHeightAt(h, t).velocity_mps, (comHeightAt(h, t + dt).height_W_m - comHeightAt(h, t - dt).height_W_m) / (2 * dt),
              1e-6);
  double total = 0.0;
  for (const auto& lift : h.lifts) total += lift.delta_z_m;
  EXPECT_NEAR(comHeightAt(h, plan.duration_s()).height_W_m, h.initial_surface_z_m + kHeight_m + total, 1e-12);
}

TEST(ComHeightPlan, FlatPlanKeepsTheHeight) {
  const FootstepPlan plan = makeFlatPlan(6, 0.2, GaitConfig{});
  const ComHeightPlan h = makeComHeightPlan(plan, kHeight_m, ComLiftConfig{});
  EXPECT_TRUE(h.lifts.empty());
  EXPECT_EQ(comHeightAt(h, 3.0).height_W_m, kHeight_m);
}

TEST(ComHeightPlan, RejectsBadInput) {
  const FootstepPlan plan = makeFlatPlan(2, 0.2, GaitConfig{});
  EXPECT_THROW(makeComHeightPlan(plan, 0.0, ComLiftConfig{}), std::invalid_argument);
  ComLiftConfig bad;
  bad.com_lift_after_s = -0.1;
  EXPECT_THROW(makeComHeightPlan(plan, kHeight_m, bad), std::invalid_argument);
}

}  // namespace
}  // namespace stairlab
