// The controller step as a whole, on HRP-4 without a simulator: fed with the sensor readings a
// robot standing at the commanded posture would give, it must allocate nothing per cycle (the
// paper's 5 ms loop), keep its targets inside the joint limits, and be deterministic.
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
  FootstepPlan plan = makeStairPlan(StairGeometry{}, GaitConfig{});
  Eigen::VectorXd half_sitting = test_support::readHalfSitting(model);
  Configuration q0{model};

  Fixture() {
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

}  // namespace
}  // namespace stairlab
