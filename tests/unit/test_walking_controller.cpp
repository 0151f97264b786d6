// The controller step as a whole, on HRP-4 without a simulator: fed with the sensor readings a
// robot standing at the commanded posture would give, it must allocate nothing per cycle (the
// paper's 5 ms loop), keep its targets inside the joint limits, be deterministic, and hold a stand's
// pattern at the soles' midpoint.
#include <algorithm>

#include <gtest/gtest.h>

#include "stabilizer/StancePosture.h"
#include "stabilizer/WalkingController.h"
#include "tests/AllocationCounter.h"
#include "tests/Hrp4HalfSitting.h"

namespace stairlab {
namespace {

const std::string kUrdf = std::string(STAIRLAB_SOURCE_DIR) + "/assets/hrp4/hrp4.urdf";


struct Fixture {
  RobotModel model = loadRobotModel(kUrdf);
  FootstepPlan plan;
  Eigen::VectorXd half_sitting = test_support::readHalfSitting(model);
  Configuration q0{model};

  // Half-sitting on the plan's first two contacts, CoM over their midpoint (as the closed loop starts).
  explicit Fixture(FootstepPlan p = makeStairPlan(StairGeometry{}, GaitConfig{})) : plan(std::move(p)) {
    q0.joints_rad = half_sitting;
    q0.base_position_W = Eigen::Vector3d(-0.04, 0.0, 0.75);
    const Contact& a = plan.contacts[0];
    const Contact& b = plan.contacts[1];
    const Contact& left = a.foot == Foot::kLeft ? a : b;
    const Contact& right = a.foot == Foot::kLeft ? b : a;
    const Eigen::Vector3d mid = 0.5 * (left.pose_W.translation() + right.pose_W.translation());
    const StanceResult r = solveStance(model, {{model.requireFrame("l_sole"), left.pose_W}, {model.requireFrame("r_sole"), right.pose_W}},
                                       mid.head<2>(), q0, 200, mid.z() + 0.78);
    EXPECT_TRUE(r.converged);
  }

  // Readings of a robot that tracks its targets exactly, its weight split evenly, CoPs centred.
  ControllerInput input(const Eigen::VectorXd& joints) const {
    ControllerInput in;
    in.joint_positions_rad = joints;
    in.left_ankle_wrench << 0, 0, 0, 0, 0, 0.5 * model.mass_kg * 9.81;
    in.right_ankle_wrench = in.left_ankle_wrench;
    return in;
  }
};

TEST(WalkingController, StepAllocatesNothingAfterStartUp) {
  if (!testing::AllocationScope::supported()) GTEST_SKIP() << "needs glibc";
  Fixture f;
  WalkingController controller(f.model, f.plan, f.half_sitting, GaitSection{}, StabilizerConfig{}, 0.005);
  controller.reset(f.q0);
  ControllerInput in = f.input(f.q0.joints_rad);
  controller.step(in);  // first cycle: first MPC solve, first swing set-up happen later too
  testing::AllocationScope scope;
  // 3 s: initial double support, a whole single support (swing trajectory built), 30 MPC solves.
  for (int k = 0; k < 600; ++k) {
    const Eigen::VectorXd& targets = controller.step(in);
    in.joint_positions_rad = targets;
  }
  EXPECT_EQ(scope.count(), 0);
  {
    testing::AllocationScope check;  // the counter itself sees Eigen allocations
    Eigen::VectorXd v(100);
    v.setZero();
    EXPECT_GE(check.count(), 1);
  }
}

// gait.pattern dcm_vrp: the same cycle allocates nothing either, and its references are the 3-D DCM
// plan's (VrpDcmPlan started at the measured CoM): CoM, DCM and the ZMP on the contact plane.
TEST(WalkingController, VrpDcmPatternStepAllocatesNothingAndFollowsItsPlan) {
  if (!testing::AllocationScope::supported()) GTEST_SKIP() << "needs glibc";
  Fixture f;
  GaitSection gait;
  gait.pattern = "dcm_vrp";
  WalkingController controller(f.model, f.plan, f.half_sitting, gait, StabilizerConfig{}, 0.005);
  controller.reset(f.q0);
  KinematicsData data(f.model);
  forwardKinematics(f.model, f.q0, data);
  VrpDcmPlan plan = makeVrpDcmPlan(f.plan, gait.plan.com_height_m);
  startVrpDcmPlan(plan, Eigen::Vector3d(centerOfMass(data).x(), centerOfMass(data).y(), gait.plan.com_height_m));
  ControllerInput in = f.input(f.q0.joints_rad);
  controller.step(in);
  testing::AllocationScope scope;
  double worst = 0.0, zmp_vrp = 0.0;
  for (int k = 1; k < 600; ++k) {
    const Eigen::VectorXd& targets = controller.step(in);
    in.joint_positions_rad = targets;
    const ControllerDiagnostics& d = controller.diagnostics();
    const VrpDcmState s = vrpDcmStateAt(plan, d.time_s);
    worst = std::max({worst, (d.com_ref_W - s.com_W).norm(), (d.dcm_ref_W - s.dcm_W).norm(),
                      (d.zmp_ref_W - zmpOnPlane(s, d.zmp_ref_W.z())).norm()});
    // The ZMP on the contact plane is the VRP's horizontal position, up to the VRP's height off
    // Δz above that plane in the first phase (its VRP follows from the cubic DCM; 1e-5 m here).
    zmp_vrp = std::max(zmp_vrp, (d.zmp_ref_W.head<2>() - s.vrp_W.head<2>()).norm());
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(zmp_vrp, 1e-4);
  EXPECT_EQ(controller.diagnostics().mpc_failures, 0);
}

TEST(WalkingController, TargetsStayInsideJointLimitsAndAreDeterministic) {
  Fixture f;
  WalkingController a(f.model, f.plan, f.half_sitting, GaitSection{}, StabilizerConfig{}, 0.005);
  WalkingController b(f.model, f.plan, f.half_sitting, GaitSection{}, StabilizerConfig{}, 0.005);
  a.reset(f.q0);
  b.reset(f.q0);
  ControllerInput in = f.input(f.q0.joints_rad);
  for (int k = 0; k < 800; ++k) {
    const Eigen::VectorXd ta = a.step(in);
    const Eigen::VectorXd& tb = b.step(in);
    ASSERT_EQ(ta, tb) << "cycle " << k;
    for (int j = 0; j < f.model.numJoints(); ++j) {
      ASSERT_GE(ta[j], f.model.joints[j].lower_rad) << f.model.joints[j].name;
      ASSERT_LE(ta[j], f.model.joints[j].upper_rad) << f.model.joints[j].name;
    }
    in.joint_positions_rad = ta;
  }
  EXPECT_EQ(a.diagnostics().wrench_qp_failures, 0);
  EXPECT_EQ(a.diagnostics().mpc_failures, 0);
  EXPECT_EQ(a.diagnostics().ik_failures, 0);
  EXPECT_EQ(a.diagnostics().phase, PhaseKind::kSingleSupport);  // 4 s in: the second step
}

// A stand (makeStandPlan): the pattern's ZMP z_d and DCM xi_d stay at the soles' midpoint, the
// pressure ratio at 0.5, over 4 s (40 MPC solves), whatever the measured state does. The MPC starts
// at rest with the CoM above that midpoint (solveStance, to 1e-9 m) and is fed the midpoint as a
// constant reference: its optimum is zero jerk, so the pattern stays put to the stance's and the
// QP's round-off (measured 7e-12 m; kStandTol_m is the stance's convergence bound).
TEST(WalkingController, StandKeepsZmpAndDcmReferencesAtTheSolesMidpoint) {
  constexpr double kStandTol_m = 1e-9;
  Fixture f(makeStandPlan(GaitConfig{}));
  const Eigen::Vector2d mid = 0.5 * (f.plan.contacts[0].pose_W.translation() + f.plan.contacts[1].pose_W.translation()).head<2>();
  WalkingController controller(f.model, f.plan, f.half_sitting, GaitSection{}, StabilizerConfig{}, 0.005);
  controller.reset(f.q0);
  ControllerInput in = f.input(f.q0.joints_rad);
  double zmp_worst = 0.0, dcm_worst = 0.0;
  for (int k = 0; k < 800; ++k) {
    in.joint_positions_rad = controller.step(in);
    const ControllerDiagnostics& d = controller.diagnostics();
    ASSERT_EQ(d.phase, PhaseKind::kInitialDoubleSupport) << "cycle " << k;
    ASSERT_EQ(d.pressure_ratio, 0.5) << "cycle " << k;
    zmp_worst = std::max(zmp_worst, (d.zmp_ref_W.head<2>() - mid).norm());
    dcm_worst = std::max(dcm_worst, (d.dcm_ref_W.head<2>() - mid).norm());
  }
  EXPECT_LT(zmp_worst, kStandTol_m);
  EXPECT_LT(dcm_worst, kStandTol_m);
  EXPECT_EQ(controller.diagnostics().mpc_failures, 0);
}

// A tread 2 cm higher than planned under the first swing: the readings are those of a robot that
// tracks its targets, its swing sole meeting the raised tread (the sensor reads 150 N once the
// commanded sole is below the tread). Touchdown detection ends the swing there, before the plan's
// landing, and the rest of the single support runs double-support control (a wrench target on
// both feet); with touchdown_switches_phase off, the same contact is recorded but ignored until
// the timed end (the swing keeps pressing, the landed foot gets no wrench target).
struct RaisedTreadRun {
  double touchdown_time_s = -1.0;   // controller time of the detected touchdown
  double planned_landing_s = 0.0;   // end of the first single support
  double landed_foot_target_n = 0.0;  // target F_z of the landed foot two cycles after touchdown
  int touchdowns = 0;
};

RaisedTreadRun runOnRaisedTread(const Fixture& f, bool switches) {
  StabilizerConfig config;
  config.touchdown.touchdown_switches_phase = switches;
  WalkingController controller(f.model, f.plan, f.half_sitting, GaitSection{}, config, 0.005);
  controller.reset(f.q0);
  RaisedTreadRun run;
  GaitPhase first_swing{};
  for (double t = 0.0; t < f.plan.duration_s(); t += 0.01) {
    first_swing = phaseAt(f.plan, t);
    if (first_swing.kind == PhaseKind::kSingleSupport) break;
  }
  run.planned_landing_s = first_swing.end_s;
  const Foot swing = first_swing.swing_foot;
  const int sole = f.model.requireFrame(swing == Foot::kLeft ? "l_sole" : "r_sole");
  const double tread_z = f.plan.contacts[first_swing.swing_to_contact].pose_W.translation().z() + 0.02;
  const double weight = f.model.mass_kg * 9.81;
  ControllerInput in = f.input(f.q0.joints_rad);
  KinematicsData data(f.model);
  int touchdown_cycle = -1;
  for (int k = 0; k * 0.005 < first_swing.end_s + 0.1; ++k) {
    const double t = k * 0.005;
    const bool swinging = t >= first_swing.start_s && t < first_swing.end_s;
    // Where the commanded swing sole is: the robot tracks its commanded configuration.
    forwardKinematics(f.model, controller.ik().configuration(), data);
    const bool on_tread = swinging && t > first_swing.start_s + 0.5 &&
                          framePose(f.model, data, sole).translation().z() <= tread_z;
    Wrench6d support = Wrench6d::Zero(), landing = Wrench6d::Zero();
    landing[5] = on_tread ? 150.0 : 0.0;
    support[5] = swinging ? weight - landing[5] : 0.5 * weight;
    if (!swinging) landing[5] = 0.5 * weight;
    (swing == Foot::kLeft ? in.left_ankle_wrench : in.right_ankle_wrench) = landing;
    (swing == Foot::kLeft ? in.right_ankle_wrench : in.left_ankle_wrench) = support;
    in.joint_positions_rad = controller.step(in);
    const ControllerDiagnostics& d = controller.diagnostics();
    if (run.touchdown_time_s < 0.0 && d.touchdowns > 0) {
      run.touchdown_time_s = d.last_touchdown_time_s;
      touchdown_cycle = k;
    }
    if (touchdown_cycle >= 0 && k == touchdown_cycle + 2 && swinging) {
      const Wrench6d& target = swing == Foot::kLeft ? d.left_wrench_target_W : d.right_wrench_target_W;
      run.landed_foot_target_n = target[5];
      EXPECT_EQ(d.early_contact, switches);
      EXPECT_EQ(d.phase, PhaseKind::kSingleSupport);  // the plan's timing is unchanged
    }
    run.touchdowns = d.touchdowns;
  }
  return run;
}

TEST(WalkingController, TouchdownOnARaisedTreadSwitchesPhaseEarly) {
  Fixture f;
  const RaisedTreadRun on = runOnRaisedTread(f, true);
  ASSERT_GT(on.touchdown_time_s, 0.0) << "no touchdown detected";
  // The sole meets the raised tread during the landing phase (a 2.75 cm descent in 0.1 s): tens
  // of ms before the plan's landing, and in the last third of single support.
  EXPECT_LT(on.touchdown_time_s, on.planned_landing_s - 0.01);
  EXPECT_GT(on.touchdown_time_s, on.planned_landing_s - 1.4 / 3.0);
  EXPECT_GE(on.landed_foot_target_n, StabilizerConfig{}.wrench.min_pressure_n - 1e-6);
  EXPECT_EQ(on.touchdowns, 1);

  const RaisedTreadRun off = runOnRaisedTread(f, false);
  EXPECT_NEAR(off.touchdown_time_s, on.touchdown_time_s, 1e-9);  // detected and recorded alike
  EXPECT_EQ(off.landed_foot_target_n, 0.0);                     // but single-support control
}

}  // namespace
}  // namespace stairlab
