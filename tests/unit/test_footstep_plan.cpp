#include "stabilizer/FootstepPlan.h"

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/AllocationCounter.h"

namespace stairlab {
namespace {

// Plan coordinates are sums and products of a few decimal numbers: exact to a few ulps.
constexpr double kGeometryTol = 1e-12;
// Phase start times accumulate about 20 durations of order 1 s: a few ulps each.
constexpr double kTimeTol = 1e-12;

std::string thrownMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no exception>";
}

TEST(FootstepPlan, DefaultsAreThePapersNumbers) {
  const GaitConfig gait;
  EXPECT_EQ(gait.single_support_s, 1.4);  // paper, Sec. IV-B
  EXPECT_EQ(gait.double_support_s, 0.2);  // paper, Sec. IV-B
  EXPECT_EQ(gait.initial_double_support_s, 0.6);
  EXPECT_EQ(gait.final_double_support_s, 0.6);
  EXPECT_EQ(gait.swing_height_m, 0.24);  // paper: "apex ... set to 24 cm"
  EXPECT_EQ(gait.com_height_m, 0.78);
  EXPECT_EQ(gait.foot_spacing_m, 0.18);
  EXPECT_EQ(gait.stair_mode, StairMode::kBothFeetPerTread);  // the paper reports mode (ii)
  EXPECT_EQ(gait.step_length_m, 0.2);
  EXPECT_EQ(gait.first_swing_foot, Foot::kRight);

  const StairGeometry stairs;  // paper, Sec. IV-A: five steps of 24 cm run and 18.5 cm rise
  EXPECT_EQ(stairs.num_steps, 5);
  EXPECT_EQ(stairs.step_height_m, 0.185);
  EXPECT_EQ(stairs.step_length_m, 0.24);

  const Contact contact;
  EXPECT_EQ(contact.half_length_m, 0.112);
  EXPECT_EQ(contact.half_width_m, 0.065);
  EXPECT_EQ(contact.friction, 0.7);
}

TEST(FootstepPlan, FieldListsNameEveryFieldOnceWithUniqueKeys) {
  std::set<std::string> keys;
  int count = 0;
  const auto collect = [&](const char* key, auto&, const FieldInfo&) {
    keys.insert(key);
    ++count;
  };
  GaitConfig gait;
  visitFields(gait, collect);
  EXPECT_EQ(count, 13);
  StairGeometry stairs;
  visitFields(stairs, collect);
  EXPECT_EQ(count, 19);
  EXPECT_EQ(keys.size(), 19u);  // leaf keys are unique across the config
}

TEST(FootstepPlan, EnumNamesRoundTrip) {
  for (StairMode mode : {StairMode::kBothFeetPerTread, StairMode::kOneFootPerTread}) {
    StairMode parsed = mode == StairMode::kBothFeetPerTread ? StairMode::kOneFootPerTread
                                                            : StairMode::kBothFeetPerTread;
    ASSERT_TRUE(parse(toString(mode), parsed));
    EXPECT_EQ(parsed, mode);
  }
  for (Foot foot : {Foot::kLeft, Foot::kRight}) {
    Foot parsed = otherFoot(foot);
    ASSERT_TRUE(parse(toString(foot), parsed));
    EXPECT_EQ(parsed, foot);
  }
  StairMode mode = StairMode::kOneFootPerTread;
  EXPECT_FALSE(parse("both", mode));
  EXPECT_EQ(mode, StairMode::kOneFootPerTread);
}

// controller-facts.md, "Airbus staircase plan": start L(-0.04, +0.09, 0), R(-0.04, -0.09, 0),
// then both feet on each step at x = 0.24 ... 1.20, z = 0.185 k (the 5th tread is the landing).
TEST(FootstepPlan, AirbusPlanReproducesTheControllerFootsteps) {
  const FootstepPlan plan = makeStairPlan(StairGeometry{}, GaitConfig{});
  ASSERT_EQ(plan.contacts.size(), 12u);
  ASSERT_EQ(plan.numSteps(), 10);

  struct Expected {
    Foot foot;
    double x, y, z;
    int surface;
  };
  // Right swings first, so the right start contact comes first (see FootstepPlan).
  std::vector<Expected> expected = {{Foot::kRight, -0.04, -0.09, 0.0, 0},
                                    {Foot::kLeft, -0.04, 0.09, 0.0, 0}};
  const double tread_x[] = {0.24, 0.48, 0.72, 0.96, 1.20};
  for (int k = 1; k <= 5; ++k) {
    expected.push_back({Foot::kRight, tread_x[k - 1], -0.09, 0.185 * k, k});
    expected.push_back({Foot::kLeft, tread_x[k - 1], 0.09, 0.185 * k, k});
  }
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE("contact " + std::to_string(i));
    const Contact& c = plan.contacts[i];
    EXPECT_EQ(c.foot, expected[i].foot);
    EXPECT_EQ(c.surface_id, expected[i].surface);
    EXPECT_NEAR(c.pose_W.translation().x(), expected[i].x, kGeometryTol);
    EXPECT_NEAR(c.pose_W.translation().y(), expected[i].y, kGeometryTol);
    EXPECT_NEAR(c.pose_W.translation().z(), expected[i].z, kGeometryTol);
    EXPECT_TRUE(c.pose_W.linear().isIdentity(0.0));  // flat treads, facing +x
    EXPECT_EQ(c.half_length_m, 0.112);
    EXPECT_EQ(c.half_width_m, 0.065);
    EXPECT_EQ(c.friction, 0.7);
  }
}

TEST(FootstepPlan, AirbusSolesFitOnTheirTreads) {
  const StairGeometry stairs;
  const FootstepPlan plan = makeStairPlan(stairs, GaitConfig{});
  for (const Contact& c : plan.contacts) {
    const double heel = c.pose_W.translation().x() - c.half_length_m;
    const double toe = c.pose_W.translation().x() + c.half_length_m;
    const int k = c.surface_id;
    if (k == 0) {
      EXPECT_LT(toe, riserX(stairs, 1));
      continue;
    }
    EXPECT_GT(heel, riserX(stairs, k));
    if (k < stairs.num_steps) {
      EXPECT_LT(toe, riserX(stairs, k + 1));
    }
    EXPECT_NEAR(c.pose_W.translation().z(), treadHeight(stairs, k), kGeometryTol);
  }
}

// Paper, Sec. IV-B: "The robot climbs the stairs in 18 s with 1.4 s single-support and 0.2 s
// double-support durations". Ten steps: T = T_init + 10 T_ss + 9 T_ds + T_final = 17 s.
TEST(FootstepPlan, AirbusPlanDurationMatchesTheTiming) {
  const GaitConfig gait;
  const FootstepPlan plan = makeStairPlan(StairGeometry{}, gait);
  const int n = 10;
  const double expected = gait.initial_double_support_s + n * gait.single_support_s +
                          (n - 1) * gait.double_support_s + gait.final_double_support_s;
  EXPECT_NEAR(plan.duration_s(), expected, kTimeTol);
  EXPECT_EQ(plan.numPhases(), 2 * n + 1);
  // The paper's 18 s is a rounded figure of the experiment (which begins and ends with the
  // robot standing); a plan within a second of it reproduces the claim.
  EXPECT_NEAR(plan.duration_s(), 18.0, 1.0);
}

TEST(FootstepPlan, StairStepsAlternateFeetAndClimbOneRiser) {
  const StairGeometry stairs;
  const FootstepPlan plan = makeStairPlan(stairs, GaitConfig{});
  for (int i = 1; i <= plan.numSteps(); ++i) {
    const Contact& from = plan.contacts[i - 1];
    const Contact& support = plan.contacts[i];
    const Contact& to = plan.contacts[i + 1];
    EXPECT_EQ(from.foot, to.foot);
    EXPECT_NE(support.foot, to.foot);
    EXPECT_NEAR(to.pose_W.translation().z() - from.pose_W.translation().z(), stairs.step_height_m,
                kGeometryTol);
  }
}

TEST(FootstepPlan, FirstSwingFootIsConfigurable) {
  GaitConfig gait;
  gait.first_swing_foot = Foot::kLeft;
  const FootstepPlan plan = makeStairPlan(StairGeometry{}, gait);
  EXPECT_EQ(plan.contacts[0].foot, Foot::kLeft);
  EXPECT_EQ(plan.contacts[2].foot, Foot::kLeft);
  EXPECT_NEAR(plan.contacts[0].pose_W.translation().y(), 0.09, kGeometryTol);
  EXPECT_EQ(phaseAt(plan, 1.0).swing_foot, Foot::kLeft);
  EXPECT_EQ(phaseAt(plan, 1.0).support_foot, Foot::kRight);
}

// Issue 22: the apex a staircase asks for is the paper's at its rise, two rises plus the same
// clearance with one foot per tread.
TEST(FootstepPlan, StairSwingHeightKeepsThePapersClearance) {
  StairGeometry stairs;
  GaitConfig gait;
  EXPECT_EQ(stairSwingHeight(stairs, gait), 0.24);
  gait.stair_mode = StairMode::kOneFootPerTread;
  EXPECT_NEAR(stairSwingHeight(stairs, gait), 0.425, kGeometryTol);
  stairs.num_steps = 1;  // a single rise: no swing climbs two
  EXPECT_NEAR(stairSwingHeight(stairs, gait), 0.24, kGeometryTol);
}

// Footsteps set back on the treads (not on the landing), both modes; 0 is the tread centre.
TEST(FootstepPlan, TreadSetbackMovesTreadFootstepsBack) {
  const StairGeometry stairs;
  for (const StairMode mode : {StairMode::kBothFeetPerTread, StairMode::kOneFootPerTread}) {
    GaitConfig gait;
    gait.stair_mode = mode;
    gait.swing_height_m = 0.45;
    const FootstepPlan centred = makeStairPlan(stairs, gait);
    gait.tread_setback_m = 0.02;
    gait.trailing_tread_setback_m = 0.02;  // both feet per tread: the second foot's own key
    const FootstepPlan back = makeStairPlan(stairs, gait);
    ASSERT_EQ(back.contacts.size(), centred.contacts.size());
    for (size_t i = 0; i < back.contacts.size(); ++i) {
      const int tread = back.contacts[i].surface_id;
      const double shift = (tread == 0 || tread == stairs.num_steps) ? 0.0 : 0.02;
      EXPECT_NEAR(back.contacts[i].pose_W.translation().x(), centred.contacts[i].pose_W.translation().x() - shift,
                  kGeometryTol)
          << "contact " << i << " on tread " << tread;
    }
  }
}

// Both feet per tread: the second foot on each tread has its own setback; a heel set back over
// the tread's edge leaves the contact the supported part of the sole, symmetric about its centre
// (the paper's centred footsteps keep the whole sole: 0.224 m on a 0.24 m run).
TEST(FootstepPlan, TrailingSetbackAndSupportedSoleOnTheTread) {
  const StairGeometry stairs;
  GaitConfig gait;
  for (const Contact& c : makeStairPlan(stairs, gait).contacts) EXPECT_EQ(c.half_length_m, 0.112);
  gait.tread_setback_m = 0.07;
  gait.trailing_tread_setback_m = 0.03;
  const FootstepPlan plan = makeStairPlan(stairs, gait);
  ASSERT_EQ(plan.numSteps(), 10);
  for (int k = 1; k < stairs.num_steps; ++k) {
    const Contact& lead = plan.contacts[2 * k];
    const Contact& trail = plan.contacts[2 * k + 1];
    ASSERT_EQ(lead.surface_id, k);
    ASSERT_EQ(trail.surface_id, k);
    const double centre = riserX(stairs, k) + 0.12;
    EXPECT_NEAR(lead.pose_W.translation().x(), centre - 0.07, kGeometryTol);
    EXPECT_NEAR(trail.pose_W.translation().x(), centre - 0.03, kGeometryTol);
    // Heel overhangs 0.07 - 0.008 and 0.03 - 0.008 m.
    EXPECT_NEAR(lead.half_length_m, 0.112 - 0.062, kGeometryTol);
    EXPECT_NEAR(trail.half_length_m, 0.112 - 0.022, kGeometryTol);
  }
  const Contact& top = plan.contacts.back();  // the landing keeps its centre and its sole
  EXPECT_EQ(top.surface_id, stairs.num_steps);
  EXPECT_EQ(top.half_length_m, 0.112);
}

// Paper, Sec. IV-C, mode (iii): exactly one foot contact per step.
TEST(FootstepPlan, OneFootPerTreadAlternatesTreads) {
  const StairGeometry stairs;
  GaitConfig gait;
  gait.stair_mode = StairMode::kOneFootPerTread;
  gait.swing_height_m = 0.45;  // must clear two risers (0.37 m)
  const FootstepPlan plan = makeStairPlan(stairs, gait);
  ASSERT_EQ(plan.numSteps(), stairs.num_steps + 1);
  for (int k = 1; k <= stairs.num_steps; ++k) {
    const Contact& c = plan.contacts[k + 1];
    EXPECT_EQ(c.surface_id, k);
    EXPECT_EQ(c.foot, k % 2 == 1 ? Foot::kRight : Foot::kLeft);
    EXPECT_NEAR(c.pose_W.translation().x(), k * stairs.step_length_m, kGeometryTol);
    EXPECT_NEAR(c.pose_W.translation().z(), k * stairs.step_height_m, kGeometryTol);
  }
  const Contact& last = plan.contacts.back();
  const Contact& before = plan.contacts[plan.contacts.size() - 2];
  EXPECT_EQ(last.surface_id, stairs.num_steps);
  EXPECT_NE(last.foot, before.foot);
  EXPECT_NEAR(last.pose_W.translation().x(), before.pose_W.translation().x(), kGeometryTol);
}

TEST(FootstepPlan, OneFootPerTreadRejectsAnApexBelowTwoRisers) {
  GaitConfig gait;
  gait.stair_mode = StairMode::kOneFootPerTread;
  EXPECT_EQ(thrownMessage([&] { makeStairPlan(StairGeometry{}, gait); }),
            "makeStairPlan: swing_height_m = 0.240000 does not exceed the largest rise of a "
            "swing 0.370000");
}

TEST(FootstepPlan, FlatPlanGeometry) {
  const GaitConfig gait;
  const int n = 6;
  const double length = 0.2;
  const FootstepPlan plan = makeFlatPlan(n, length, gait);
  ASSERT_EQ(plan.numSteps(), n);
  for (std::size_t i = 0; i < plan.contacts.size(); ++i) {
    const Contact& c = plan.contacts[i];
    const int k = static_cast<int>(i) - 1;  // footstep number, <= 0 for the start contacts
    const double x = k <= 0 ? 0.0 : (k < n ? k * length : (n - 1) * length);
    EXPECT_NEAR(c.pose_W.translation().x(), x, kGeometryTol) << "contact " << i;
    EXPECT_NEAR(c.pose_W.translation().y(), c.foot == Foot::kLeft ? 0.09 : -0.09, kGeometryTol);
    EXPECT_EQ(c.pose_W.translation().z(), 0.0);
    if (i > 0) {
      EXPECT_NE(c.foot, plan.contacts[i - 1].foot);
    }
  }
  EXPECT_NEAR(plan.duration_s(), 0.6 + n * 1.4 + (n - 1) * 0.2 + 0.6, kTimeTol);
  EXPECT_EQ(thrownMessage([&] { makeFlatPlan(1, length, gait); }), "makeFlatPlan: num_steps = 1");
}

// A stand: the flat plan's two initial contacts and no step; one initial double support that
// every time maps to, both feet in contact, the weight split evenly (rho = 0.5) throughout.
TEST(FootstepPlan, StandPlanHasNoStepAndAnEvenSplitAtAllTimes) {
  GaitConfig gait;
  gait.first_swing_foot = Foot::kLeft;
  const FootstepPlan plan = makeStandPlan(gait);
  const FootstepPlan flat = makeFlatPlan(2, 0.2, gait);
  ASSERT_EQ(plan.contacts.size(), 2u);
  EXPECT_EQ(plan.numSteps(), 0);
  ASSERT_EQ(plan.numPhases(), 1);
  EXPECT_EQ(plan.duration_s(), gait.initial_double_support_s);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(plan.contacts[i].foot, flat.contacts[i].foot);
    EXPECT_TRUE(plan.contacts[i].pose_W.isApprox(flat.contacts[i].pose_W, kGeometryTol)) << "contact " << i;
  }
  for (double t : {-1.0, 0.0, 0.3, gait.initial_double_support_s, 5.0, 100.0}) {
    const GaitPhase phase = phaseAt(plan, t);
    EXPECT_EQ(phase.kind, PhaseKind::kInitialDoubleSupport) << "t = " << t;
    EXPECT_EQ(phase.index, 0);
    EXPECT_EQ(phase.step, 0);
    ASSERT_TRUE(phase.left_contact >= 0 && phase.right_contact >= 0) << "t = " << t;
    EXPECT_EQ(plan.contacts[phase.left_contact].foot, Foot::kLeft);
    EXPECT_EQ(plan.contacts[phase.right_contact].foot, Foot::kRight);
    EXPECT_EQ(phase.support_contact, -1);
    EXPECT_EQ(pressureRatio(plan, phase), 0.5) << "t = " << t;
  }
}

TEST(FootstepPlan, PhaseLookupAtBoundaries) {
  const GaitConfig gait;
  const FootstepPlan plan = makeStairPlan(StairGeometry{}, gait);
  const int n = plan.numSteps();
  const double period = gait.single_support_s + gait.double_support_s;
  for (int k = 0; k < plan.numPhases(); ++k) {
    SCOPED_TRACE("phase " + std::to_string(k));
    // Closed-form start of phase k, independent of the plan's table.
    double start = 0.0;
    if (k >= 1) {
      const int i = (k + 1) / 2;  // step of this phase
      start = gait.initial_double_support_s + (i - 1) * period;
      if (k % 2 == 0) {
        start += gait.single_support_s;
      }
    }
    const GaitPhase mid = phaseAt(plan, start + 0.05);
    EXPECT_EQ(mid.index, k);
    EXPECT_NEAR(mid.start_s, start, kTimeTol);

    const GaitPhase at_start = phaseAt(plan, mid.start_s);  // exact table boundary
    EXPECT_EQ(at_start.index, k);
    EXPECT_EQ(at_start.progress, 0.0);
    const GaitPhase before_end = phaseAt(plan, mid.end_s - 1e-9);
    EXPECT_EQ(before_end.index, k);
    EXPECT_NEAR(before_end.progress, 1.0, 1e-8);  // 1e-9 s over phases of >= 0.2 s

    if (k == 0) {
      EXPECT_EQ(mid.kind, PhaseKind::kInitialDoubleSupport);
    } else if (k == 2 * n) {
      EXPECT_EQ(mid.kind, PhaseKind::kFinalDoubleSupport);
    } else if (k % 2 == 1) {
      const int i = (k + 1) / 2;
      EXPECT_EQ(mid.kind, PhaseKind::kSingleSupport);
      EXPECT_NEAR(mid.end_s - mid.start_s, gait.single_support_s, kTimeTol);
      EXPECT_EQ(mid.step, i);
      EXPECT_EQ(mid.support_contact, i);
      EXPECT_EQ(mid.swing_from_contact, i - 1);
      EXPECT_EQ(mid.swing_to_contact, i + 1);
      EXPECT_EQ(mid.swing_foot, plan.contacts[i + 1].foot);
      EXPECT_EQ(mid.support_foot, plan.contacts[i].foot);
      EXPECT_EQ(mid.swing_foot == Foot::kLeft ? mid.left_contact : mid.right_contact, -1);
      EXPECT_EQ(mid.support_foot == Foot::kLeft ? mid.left_contact : mid.right_contact, i);
    } else {
      EXPECT_EQ(mid.kind, PhaseKind::kDoubleSupport);
      EXPECT_NEAR(mid.end_s - mid.start_s, gait.double_support_s, kTimeTol);
    }
    if (mid.kind != PhaseKind::kSingleSupport) {
      ASSERT_GE(mid.left_contact, 0);
      ASSERT_GE(mid.right_contact, 0);
      EXPECT_EQ(plan.contacts[mid.left_contact].foot, Foot::kLeft);
      EXPECT_EQ(plan.contacts[mid.right_contact].foot, Foot::kRight);
      EXPECT_EQ(std::abs(mid.left_contact - mid.right_contact), 1);
      EXPECT_EQ(std::min(mid.left_contact, mid.right_contact), mid.step);
    }
  }
  const GaitPhase before = phaseAt(plan, -1.0);
  EXPECT_EQ(before.kind, PhaseKind::kInitialDoubleSupport);
  EXPECT_EQ(before.progress, 0.0);
  for (double t : {plan.duration_s(), plan.duration_s() + 5.0}) {
    const GaitPhase after = phaseAt(plan, t);
    EXPECT_EQ(after.kind, PhaseKind::kFinalDoubleSupport);
    EXPECT_EQ(after.progress, 1.0);
  }
}

// Paper, Sec. II-C: rho goes from rho_init in {0, 1} at the start of double support to
// 1 - rho_init at its end; the ramp is linear (controller-facts).
TEST(FootstepPlan, PressureRatioRampEndpointsAndLinearity) {
  EXPECT_EQ(pressureRatioRamp(0.0, 0.0), 0.0);
  EXPECT_EQ(pressureRatioRamp(0.0, 1.0), 1.0);
  EXPECT_EQ(pressureRatioRamp(1.0, 0.0), 1.0);
  EXPECT_EQ(pressureRatioRamp(1.0, 1.0), 0.0);
  EXPECT_EQ(pressureRatioRamp(1.0, 1.5), 0.0);   // progress clamped
  EXPECT_EQ(pressureRatioRamp(0.0, -0.5), 0.0);
  std::mt19937 rng(20190520);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr double kRoundingTol = 1e-15;  // one multiply-add on numbers in [0, 1]
  for (int trial = 0; trial < 100; ++trial) {
    const double s = unit(rng);
    EXPECT_NEAR(pressureRatioRamp(0.0, s), s, kRoundingTol);
    EXPECT_NEAR(pressureRatioRamp(1.0, s), 1.0 - s, kRoundingTol);
    // Linearity: the value at a convex combination is the combination of the values.
    const double a = unit(rng), b = unit(rng), w = unit(rng);
    EXPECT_NEAR(pressureRatioRamp(1.0, w * a + (1 - w) * b),
                w * pressureRatioRamp(1.0, a) + (1 - w) * pressureRatioRamp(1.0, b), 4 * kRoundingTol);
  }
}

// The ramp exists to remove the force discontinuity at contact switches (paper, Sec. II-C): rho
// must be continuous over the whole plan, equal to the support foot's share in single support.
TEST(FootstepPlan, PressureRatioIsContinuousOverThePlan) {
  const FootstepPlan plan = makeStairPlan(StairGeometry{}, GaitConfig{});
  for (int k = 0; k < plan.numPhases(); ++k) {
    const GaitPhase phase = phaseAt(plan, k == 0 ? 0.0 : plan.phase_end_s[k - 1]);
    ASSERT_EQ(phase.index, k);
    GaitPhase end = phase;
    end.progress = 1.0;
    const double rho_end = pressureRatio(plan, end);
    if (phase.kind == PhaseKind::kSingleSupport) {
      EXPECT_EQ(pressureRatio(plan, phase), phase.support_foot == Foot::kLeft ? 1.0 : 0.0);
    }
    if (phase.kind == PhaseKind::kDoubleSupport) {
      const double rho_start = pressureRatio(plan, phase);
      EXPECT_TRUE(rho_start == 0.0 || rho_start == 1.0);
      EXPECT_EQ(rho_end, 1.0 - rho_start);
    }
    if (k + 1 < plan.numPhases()) {
      EXPECT_EQ(rho_end, pressureRatio(plan, phaseAt(plan, plan.phase_end_s[k]))) << "phase " << k;
    }
  }
  EXPECT_EQ(pressureRatio(plan, phaseAt(plan, 0.0)), 0.5);
  EXPECT_EQ(pressureRatio(plan, phaseAt(plan, plan.duration_s())), 0.5);
}

TEST(FootstepPlan, LookupsDoNotAllocate) {
  if (!testing::AllocationScope::supported()) GTEST_SKIP() << "allocation counting needs glibc";
  const FootstepPlan plan = makeStairPlan(StairGeometry{}, GaitConfig{});
  double sum = 0.0;
  testing::AllocationScope scope;
  for (double t = -0.5; t < plan.duration_s() + 0.5; t += 0.005) {
    const GaitPhase phase = phaseAt(plan, t);
    sum += pressureRatio(plan, phase) + phase.progress;
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_GT(sum, 0.0);
  // The counter itself works: a copy of the contacts (operator new) and an Eigen vector (malloc)
  // allocate.
  const std::vector<Contact> copy = plan.contacts;
  const long after_copy = scope.count();
  EXPECT_GE(after_copy, 1);
  const Eigen::VectorXd probe_eigen = Eigen::VectorXd::Zero(100);
  EXPECT_GE(scope.count(), after_copy + 1);
}

TEST(FootstepPlan, BadInputIsRejectedWithItsValue) {
  GaitConfig gait;
  gait.double_support_s = 0.0;
  EXPECT_EQ(thrownMessage([&] { makeFlatPlan(4, 0.2, gait); }),
            "makePlan: double_support_s = 0.000000");
  FootstepPlan plan = makeFlatPlan(4, 0.2, GaitConfig{});
  std::vector<Contact> contacts = plan.contacts;
  contacts[3].foot = contacts[2].foot;
  EXPECT_EQ(thrownMessage([&] { makePlan(contacts, GaitConfig{}); }),
            "makePlan: contacts do not alternate feet at index 3");
  EXPECT_EQ(thrownMessage([&] { makePlan({plan.contacts[0]}, GaitConfig{}); }), "makePlan: number of contacts = 1");
  StairGeometry stairs;
  stairs.num_steps = 0;
  EXPECT_EQ(thrownMessage([&] { makeStairPlan(stairs, GaitConfig{}); }),
            "makeStairPlan: num_steps = 0");
}

}  // namespace
}  // namespace stairlab
