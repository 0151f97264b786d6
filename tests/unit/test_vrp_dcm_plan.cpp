// The height-aware pattern (gait.pattern: dcm_vrp): the 3-D DCM with a virtual repellent point
// against its equations, ξ̇ = (ξ − v)/b with v the plan's VRP, ċ = (ξ − c)/b, c̈ = (c − v)/b², on
// the paper's staircase (Airbus geometry, both feet per tread).
#include <cmath>

#include <gtest/gtest.h>

#include "stabilizer/ModelPredictiveControl.h"
#include "stabilizer/VrpDcmPlan.h"
#include "tests/AllocationCounter.h"

namespace stairlab {
namespace {

constexpr double kHeight_m = 0.78;

FootstepPlan airbusPlan() { return makeStairPlan(StairGeometry{}, GaitConfig{}); }

// Sample times strictly inside the phases (and 2 s past the end), away from the boundaries by more
// than the finite-difference step.
std::vector<double> interiorTimes(const FootstepPlan& plan) {
  std::vector<double> times;
  double start = 0.0;
  for (double end : plan.phase_end_s) {
    for (int i = 1; i < 20; ++i) times.push_back(start + (end - start) * i / 20.0);
    start = end;
  }
  for (int i = 1; i <= 20; ++i) times.push_back(start + 0.1 * i);
  return times;
}

TEST(VrpDcmPlan, TimeConstantIsTheLipmOne) {
  const VrpDcmPlan p = makeVrpDcmPlan(airbusPlan(), kHeight_m);
  EXPECT_NEAR(p.b_s, 1.0 / lipmOmega(kHeight_m), 1e-15);
  EXPECT_EQ(p.segments.size(), airbusPlan().phase_end_s.size());
}

TEST(VrpDcmPlan, RefusesBadInput) {
  EXPECT_THROW(makeVrpDcmPlan(airbusPlan(), 0.0), std::invalid_argument);
  EXPECT_THROW(makeVrpDcmPlan(airbusPlan(), kHeight_m, -9.81), std::invalid_argument);
  EXPECT_THROW(makeVrpDcmPlan(FootstepPlan{}, kHeight_m), std::invalid_argument);
}

// ξ̇ = (ξ − v)/b piecewise, with v the VRP computed independently from the footstep plan (z_ideal
// raised by Δz) after the first phase, and the VRP the plan reports (ξ − b ξ̇) in it. ξ̇ is checked
// against central differences (h = 1e-5 s: truncation ~ h² |ξ⃛| ~ 1e-9 m/s, round-off
// ~ eps |ξ| / h ~ 1e-10 m/s) and the reported ξ̇.
TEST(VrpDcmPlan, DcmFollowsItsEquationPiecewise) {
  const FootstepPlan plan = airbusPlan();
  const VrpDcmPlan p = makeVrpDcmPlan(plan, kHeight_m);
  const double h = 1e-5, b = p.b_s;
  for (double t : interiorTimes(plan)) {
    const VrpDcmState s = vrpDcmStateAt(p, t);
    const Eigen::Vector3d fd = (vrpDcmStateAt(p, t + h).dcm_W - vrpDcmStateAt(p, t - h).dcm_W) / (2 * h);
    EXPECT_LT((fd - s.dcmd_W).norm(), 1e-7) << "t = " << t;
    const Eigen::Vector3d v = t >= plan.phase_end_s[0] ? referenceVrpAt(plan, kHeight_m, t) : s.vrp_W;
    EXPECT_LT((s.dcmd_W - (s.dcm_W - v) / b).norm(), 1e-9) << "t = " << t;
    if (t >= plan.phase_end_s[0]) {
      EXPECT_LT((s.vrp_W - v).norm(), 1e-12) << "t = " << t;
    }
  }
}

// At every phase boundary ξ, ξ̇, v and the CoM state join (v continuous makes ξ C¹ and c C²).
TEST(VrpDcmPlan, ContinuousAtPhaseBoundaries) {
  const FootstepPlan plan = airbusPlan();
  const VrpDcmPlan p = makeVrpDcmPlan(plan, kHeight_m);
  const double e = 1e-9;
  for (double t : plan.phase_end_s) {
    const VrpDcmState a = vrpDcmStateAt(p, t - e), z = vrpDcmStateAt(p, t + e);
    EXPECT_LT((a.dcm_W - z.dcm_W).norm(), 1e-8) << "t = " << t;
    EXPECT_LT((a.dcmd_W - z.dcmd_W).norm(), 1e-6) << "t = " << t;
    EXPECT_LT((a.vrp_W - z.vrp_W).norm(), 1e-6) << "t = " << t;
    EXPECT_LT((a.com_W - z.com_W).norm(), 1e-8) << "t = " << t;
    EXPECT_LT((a.comd_W - z.comd_W).norm(), 1e-7) << "t = " << t;
    EXPECT_LT((a.comdd_W - z.comdd_W).norm(), 1e-6) << "t = " << t;
  }
}

// The DCM ends at rest on the last VRP: the midpoint of the final contacts, Δz above the top
// tread; after the plan it stays there and the CoM converges to it.
TEST(VrpDcmPlan, FinalDcmRestsOnTheLastVrp) {
  const FootstepPlan plan = airbusPlan();
  const VrpDcmPlan p = makeVrpDcmPlan(plan, kHeight_m);
  const auto& c = plan.contacts;
  const Eigen::Vector3d last = 0.5 * (c[c.size() - 1].pose_W.translation() + c[c.size() - 2].pose_W.translation()) +
                               Eigen::Vector3d(0, 0, kHeight_m);
  const VrpDcmState end = vrpDcmStateAt(p, plan.duration_s());
  EXPECT_LT((end.dcm_W - last).norm(), 1e-12);
  EXPECT_LT(end.dcmd_W.norm(), 1e-12);
  EXPECT_NEAR(last.z(), 5 * 0.185 + kHeight_m, 1e-12);
  const VrpDcmState later = vrpDcmStateAt(p, plan.duration_s() + 10 * p.b_s);
  EXPECT_LT((later.dcm_W - last).norm(), 1e-12);
  EXPECT_LT((later.com_W - last).norm(), 1e-4 * (end.com_W - last).norm() + 1e-12);
  EXPECT_LT((later.com_W - last).norm(), (end.com_W - last).norm());
}

// The CoM: starts at rest where it is told (ξ = c, ċ = c̈ = 0), its closed form agrees with an
// independent RK4 integration of ċ = (ξ − c)/b driven by the planned ξ (1 ms steps: error
// ~ (dt/b)^4 ~ 1e-10 relative), ċ and c̈ are its derivatives, and c̈ = (c − v)/b².
TEST(VrpDcmPlan, ComFollowsTheDcmDynamics) {
  const FootstepPlan plan = airbusPlan();
  VrpDcmPlan p = makeVrpDcmPlan(plan, kHeight_m);
  const Eigen::Vector3d start(0.01, -0.02, kHeight_m);
  startVrpDcmPlan(p, start);
  const double b = p.b_s;
  const VrpDcmState s0 = vrpDcmStateAt(p, 0.0);
  EXPECT_LT((s0.com_W - start).norm(), 1e-15);
  EXPECT_LT((s0.dcm_W - start).norm(), 1e-15);
  EXPECT_LT(s0.comd_W.norm(), 1e-12);
  EXPECT_LT(s0.comdd_W.norm(), 1e-12);

  Eigen::Vector3d c = start;
  const double dt = 1e-3;
  const int n = static_cast<int>(std::round((plan.duration_s() + 2.0) / dt));
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = i * dt;
    auto f = [&](double tt, const Eigen::Vector3d& cc) -> Eigen::Vector3d {
      return (vrpDcmStateAt(p, tt).dcm_W - cc) / b;
    };
    const Eigen::Vector3d k1 = f(t, c), k2 = f(t + dt / 2, c + dt / 2 * k1), k3 = f(t + dt / 2, c + dt / 2 * k2),
                          k4 = f(t + dt, c + dt * k3);
    c += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    worst = std::max(worst, (c - vrpDcmStateAt(p, t + dt).com_W).norm());
  }
  EXPECT_LT(worst, 1e-7);

  const double h = 1e-5;
  for (double t : interiorTimes(plan)) {
    const VrpDcmState s = vrpDcmStateAt(p, t);
    const VrpDcmState lo = vrpDcmStateAt(p, t - h), hi = vrpDcmStateAt(p, t + h);
    EXPECT_LT(((hi.com_W - lo.com_W) / (2 * h) - s.comd_W).norm(), 1e-7) << "t = " << t;
    EXPECT_LT(((hi.comd_W - lo.comd_W) / (2 * h) - s.comdd_W).norm(), 1e-6) << "t = " << t;
    EXPECT_LT((s.comdd_W - (s.com_W - s.vrp_W) / (b * b)).norm(), 1e-9) << "t = " << t;
    // Its horizontal DCM is the LIPM's c + ċ/ω, what the stabilizer's observer measures.
    PendulumState ps;
    ps.com_W = s.com_W;
    ps.comd_W = s.comd_W;
    EXPECT_LT((dcm(ps, lipmOmega(kHeight_m)) - s.dcm_W).norm(), 1e-12) << "t = " << t;
  }
}

// The height follows the contacts: it never decreases on the ascent, stays below the DCM's (the
// DCM leads), is within 1 cm of Δz above the support sole in the middle of every single support
// (it lags the last rise early in one and leads the next one late in it: the lift is centred on the
// weight-moving double support) and ends Δz above the top tread.
TEST(VrpDcmPlan, HeightFollowsTheContacts) {
  const FootstepPlan plan = airbusPlan();
  const VrpDcmPlan p = makeVrpDcmPlan(plan, kHeight_m);
  double previous = -1.0;
  for (double t = 0.0; t < plan.duration_s() + 2.0; t += 0.005) {
    const VrpDcmState s = vrpDcmStateAt(p, t);
    EXPECT_GE(s.com_W.z(), previous - 1e-12) << "t = " << t;
    EXPECT_LE(s.com_W.z(), s.dcm_W.z() + 1e-12) << "t = " << t;
    previous = s.com_W.z();
    const GaitPhase phase = phaseAt(plan, t);
    if (phase.kind == PhaseKind::kSingleSupport && phase.progress >= 0.45 && phase.progress <= 0.55) {
      const double sole_z = plan.contacts[phase.support_contact].pose_W.translation().z();
      EXPECT_NEAR(s.com_W.z() - sole_z, kHeight_m, 0.01) << "t = " << t;
    }
  }
  EXPECT_NEAR(vrpDcmStateAt(p, plan.duration_s() + 5.0).com_W.z(), 5 * 0.185 + kHeight_m, 1e-4);
  // Flat ground: no vertical motion at all.
  const VrpDcmPlan flat = makeVrpDcmPlan(makeFlatPlan(6, 0.2, GaitConfig{}), kHeight_m);
  for (double t = 0.0; t < 15.0; t += 0.01) {
    EXPECT_NEAR(vrpDcmStateAt(flat, t).com_W.z(), kHeight_m, 1e-12);
    EXPECT_NEAR(vrpDcmStateAt(flat, t).comdd_W.z(), 0.0, 1e-12);
  }
}

// The ZMP reference given to the stabilizer: the planned force line meets the VRP's contact plane
// at the eCMP v − Δz e_z, and the force m (c̈ + g e_z) there is m ω² (c − r), the wrench of eq.
// (wrench-pi) plus the vertical feedforward the controller adds.
TEST(VrpDcmPlan, ZmpOnTheContactPlaneIsTheEcmp) {
  const FootstepPlan plan = airbusPlan();
  const VrpDcmPlan p = makeVrpDcmPlan(plan, kHeight_m);
  const double w2 = 1.0 / (p.b_s * p.b_s);
  for (double t : interiorTimes(plan)) {
    const VrpDcmState s = vrpDcmStateAt(p, t);
    const Eigen::Vector3d ecmp = s.vrp_W - Eigen::Vector3d(0, 0, kHeight_m);
    const Eigen::Vector3d zmp = zmpOnPlane(s, ecmp.z());
    EXPECT_LT((zmp - ecmp).norm(), 1e-9) << "t = " << t;
    const Eigen::Vector3d force_per_kg = s.comdd_W + Eigen::Vector3d(0, 0, kGravity_mps2);
    EXPECT_LT((force_per_kg - w2 * (s.com_W - ecmp)).norm(), 1e-9) << "t = " << t;
  }
}

// The first phase's VRP follows from the cubic DCM (v = ξ − b ξ̇): its eCMP, the ZMP the stabilizer
// is given, stays within the two soles' hull while the CoM starts from rest between them (also
// from a CoM 2 cm off the midpoint), and stays on the ground.
TEST(VrpDcmPlan, InitialDoubleSupportZmpStaysInTheSupportHull) {
  const FootstepPlan plan = airbusPlan();
  VrpDcmPlan p = makeVrpDcmPlan(plan, kHeight_m);
  auto sole = [&](int i) {
    const Contact& c = plan.contacts[i];
    SoleRectangle r;
    r.center_W = c.pose_W.translation().head<2>();
    r.half_length_m = c.half_length_m;
    r.half_width_m = c.half_width_m;
    return r;
  };
  const SupportPolygon hull = supportPolygon(sole(0), sole(1));
  const Eigen::Vector3d mid = 0.5 * (plan.contacts[0].pose_W.translation() + plan.contacts[1].pose_W.translation());
  for (const Eigen::Vector3d& offset : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.02, 0, 0), Eigen::Vector3d(0, 0.02, 0)}) {
    startVrpDcmPlan(p, mid + offset + Eigen::Vector3d(0, 0, kHeight_m));
    for (double t = 0.0; t <= plan.phase_end_s[0]; t += 0.005) {
      const VrpDcmState s = vrpDcmStateAt(p, t);
      const Eigen::Vector3d ecmp = zmpOnPlane(s, 0.0);
      EXPECT_LT(polygonViolation(hull, ecmp.head<2>()), 0.0) << "t = " << t << ", ecmp " << ecmp.transpose();
      EXPECT_NEAR(s.vrp_W.z(), kHeight_m, 1e-3) << "t = " << t;
    }
  }
}

// A stand (no steps): the CoM moves from where it starts to the feet's midpoint and rests there.
TEST(VrpDcmPlan, StandPlanSettlesOnTheMidpoint) {
  const FootstepPlan plan = makeStandPlan(GaitConfig{});
  VrpDcmPlan p = makeVrpDcmPlan(plan, kHeight_m);
  startVrpDcmPlan(p, Eigen::Vector3d(0.02, 0.01, kHeight_m));
  const VrpDcmState s = vrpDcmStateAt(p, plan.duration_s() + 5.0);
  EXPECT_LT((s.com_W - Eigen::Vector3d(0, 0, kHeight_m)).norm(), 1e-6);
  EXPECT_LT(s.comd_W.norm(), 1e-5);
}

TEST(VrpDcmPlan, EvaluationAndRestartAllocateNothing) {
  if (!testing::AllocationScope::supported()) GTEST_SKIP() << "needs glibc";
  VrpDcmPlan p = makeVrpDcmPlan(airbusPlan(), kHeight_m);
  double sum = 0.0;
  testing::AllocationScope scope;
  startVrpDcmPlan(p, Eigen::Vector3d(0.0, 0.0, kHeight_m));
  for (double t = 0.0; t < 20.0; t += 0.005) sum += vrpDcmStateAt(p, t).com_W.x() + zmpOnPlane(vrpDcmStateAt(p, t), 0.0).x();
  EXPECT_EQ(scope.count(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace stairlab
