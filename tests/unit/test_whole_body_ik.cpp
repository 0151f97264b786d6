// Whole-body IK (Sec. III-D) against independent computations: the closed-form response of the
// tracking law, brute-force joint-limit checks, the weighted-average equilibrium of two conflicting
// tasks, finite differences of J v for J̇ v, and the HRP-4 CoM-shift claim of the brief.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "stabilizer/WholeBodyIk.h"
#include "tests/Hrp4HalfSitting.h"

namespace stairlab {
namespace {

const std::string kHrp4Urdf = std::string(STAIRLAB_SOURCE_DIR) + "/assets/hrp4/hrp4.urdf";

// Planar 3R arm (joints about y, links along x) on a floating root "base". link3 carries the
// end-effector frame "ee" 0.2 m ahead. Joint 3 has a narrow range and a low velocity limit for the
// limit tests.
const char* kArmUrdf = R"(<?xml version="1.0"?>
<robot name="arm">
  <link name="base">
    <inertial><origin xyz="0 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="link1">
    <inertial><origin xyz="0.15 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.125 0 0"/><mass value="0.8"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/></inertial>
  </link>
  <link name="link3">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>
  <link name="ee"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="5.0"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/><origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="5.0"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link2"/><child link="link3"/><origin xyz="0.25 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="10" velocity="1.0"/>
  </joint>
  <joint name="ee_fixed" type="fixed">
    <parent link="link3"/><child link="ee"/><origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>
</robot>
)";

constexpr double kDt = 0.005;

RobotModel armModel() { return parseRobotModel(kArmUrdf, "<arm>"); }

Configuration armStart(const RobotModel& model) {
  Configuration q(model);
  q.base_position_W = Eigen::Vector3d(0.1, -0.2, 0.5);
  q.joints_rad << 0.5, -1.2, 0.6;  // bent, well away from the stretched singularity
  return q;
}

// IK on the arm: every slot inactive except the pelvis, which becomes a stiff 6D task holding the
// root where it is (the "fixed-ish base"); the foot slots are both put on the end effector.
IkConfig armConfig() {
  IkConfig c;
  c.ik_left_foot_frame = "ee";
  c.ik_right_foot_frame = "ee";
  c.ik_chest_frame = "link3";
  return c;
}

void holdBaseOnly(WholeBodyIk& ik) {
  ik.leftFoot().active = false;
  ik.rightFoot().active = false;
  ik.chest().active = false;
  ik.com().active = false;
  ik.posture().active = false;
  FrameTask& base = ik.pelvis();
  base.active = true;
  base.yaw_mode = YawMode::kTarget;
  base.weight.setConstant(1e4);
  base.stiffness.setConstant(100.0);
  base.damping.setConstant(20.0);
  base.target_pose_W = framePose(ik.model(), ik.kinematics(), base.frame);
  base.target_velocity_W.setZero();
}

// Weights on the three coordinates a planar 3R arm controls: pitch (angular y), x and z.
Vector6d planarAxes(double w) { return (Vector6d() << 0, w, 0, w, 0, w).finished(); }

Eigen::Isometry3d eePose(const WholeBodyIk& ik, int frame) { return framePose(ik.model(), ik.kinematics(), frame); }

// Closed-form solution of e'' = -K e - B e' with e(0) = e0, e'(0) = 0 (underdamped, B^2 < 4K).
double trackingResponse(double K, double B, double e0, double t) {
  const double zeta_w = 0.5 * B;
  const double wd = std::sqrt(K - zeta_w * zeta_w);
  return e0 * std::exp(-zeta_w * t) * (std::cos(wd * t) + zeta_w / wd * std::sin(wd * t));
}

TEST(WholeBodyIk, DefaultsAreThePapersValues) {
  const IkConfig c;
  // Sec. III-D task weights.
  EXPECT_EQ(c.contact_weight, 10000.0);
  EXPECT_EQ(c.com_weight, 1000.0);
  EXPECT_EQ(c.swing_foot_weight, 500.0);
  EXPECT_EQ(c.chest_weight, 100.0);
  EXPECT_EQ(c.pelvis_weight, 100.0);  // the paper's code (every release); its text prints 10
  EXPECT_EQ(c.com_joints, "all");     // not the paper's code's "legs": measured worse here (docs/controller.md)
  EXPECT_EQ(c.posture_weight, 10.0);
  // Contact gains (K = 1 Hz^2, B = 300 Hz) and the single-support translation stiffness 1000 Hz^2.
  EXPECT_EQ(c.foot_contact_stiffness, 1.0);
  EXPECT_EQ(c.foot_contact_damping, 300.0);
  EXPECT_EQ(c.support_foot_linear_stiffness, 1000.0);
  // Controller-facts stiffnesses.
  EXPECT_EQ(c.com_stiffness_xy, 1000.0);
  EXPECT_EQ(c.com_stiffness_z, 100.0);
  EXPECT_EQ(c.swing_foot_stiffness, 2000.0);
  EXPECT_EQ(c.chest_stiffness, 10.0);
  EXPECT_EQ(c.pelvis_stiffness, 10.0);
  EXPECT_EQ(c.posture_stiffness, 1.0);
  EXPECT_EQ(c.ik_dt_s, 0.005);
  // Leaf keys are unique (the YAML loader reads the config through this list).
  IkConfig mutable_config;
  std::set<std::string> keys;
  int count = 0;
  visitFields(mutable_config, [&](const char* key, auto&, const FieldInfo&) {
    keys.insert(key);
    ++count;
  });
  EXPECT_EQ(static_cast<int>(keys.size()), count);

  // The tasks built from the defaults carry them, with B = 2 sqrt(K) where the paper gives no B.
  const RobotModel model = loadRobotModel(kHrp4Urdf);
  WholeBodyIk ik(model, c, Configuration(model));
  EXPECT_EQ(ik.leftFoot().weight, Vector6d::Constant(10000.0));
  EXPECT_EQ(ik.rightFoot().damping, Vector6d::Constant(300.0));
  EXPECT_EQ(ik.com().weight, Eigen::Vector3d::Constant(1000.0));
  EXPECT_DOUBLE_EQ(ik.com().damping.x(), 2.0 * std::sqrt(1000.0));
  EXPECT_DOUBLE_EQ(ik.chest().damping[0], 2.0 * std::sqrt(10.0));
  EXPECT_DOUBLE_EQ(ik.posture().damping[0], 2.0);
  ik.setFootContact(Foot::kLeft, Eigen::Isometry3d::Identity(), Vector6d::Zero(), true);
  EXPECT_EQ(ik.leftFoot().stiffness, (Vector6d() << 1, 1, 1, 1000, 1000, 1000).finished());
  ik.setFootSwing(Foot::kRight, Eigen::Isometry3d::Identity(), Vector6d::Zero(), Vector6d::Zero());
  EXPECT_EQ(ik.rightFoot().weight, Vector6d::Constant(500.0));
  EXPECT_DOUBLE_EQ(ik.rightFoot().damping[3], 2.0 * std::sqrt(2000.0));
}

// J̇ v against central finite differences of J(q(t)) v along q(t) = q0 (+) v t (constant v, so
// d/dt (J v) = J̇ v exactly). Step h = 1e-5: truncation ~ h^2 |d^3(Jv)/dt^3| ~ 1e-9, round-off
// ~ eps |Jv| / h ~ 1e-10; tolerance 1e-6 of the bias magnitude scale (1 + |J̇v|).
void checkAccelerationBias(const RobotModel& model, const std::vector<int>& frames, std::mt19937& rng) {
  const int nv = model.numVelocities();
  const double h = 1e-5;
  const double tol = 1e-6;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  KinematicsData data(model), plus(model), minus(model);
  VelocityKinematicsData vel(model);
  Eigen::MatrixXd Jp(6, nv), Jm(6, nv), Cp(3, nv), Cm(3, nv);
  for (int trial = 0; trial < 5; ++trial) {
    Configuration q(model), qp(model), qm(model);
    q.base_position_W = Eigen::Vector3d(u(rng), u(rng), u(rng));
    q.base_orientation_W = Eigen::Quaterniond(1.0, 0.4 * u(rng), 0.4 * u(rng), 0.4 * u(rng)).normalized();
    for (int j = 0; j < model.numJoints(); ++j) q.joints_rad[j] = u(rng);
    Eigen::VectorXd v(nv);
    for (int k = 0; k < nv; ++k) v[k] = 2.0 * u(rng);
    forwardKinematics(model, q, data);
    velocityKinematics(model, data, v, vel);
    integrateConfiguration(q, v, h, qp);
    integrateConfiguration(q, v, -h, qm);
    forwardKinematics(model, qp, plus);
    forwardKinematics(model, qm, minus);
    for (int frame : frames) {
      frameJacobian(model, plus, frame, Jp);
      frameJacobian(model, minus, frame, Jm);
      const Vector6d fd = (Jp * v - Jm * v) / (2 * h);
      const Vector6d bias = frameAccelerationBias(model, data, vel, frame);
      EXPECT_LT((fd - bias).norm(), tol * (1.0 + bias.norm())) << model.frames[frame].name << " trial " << trial;
    }
    comJacobian(model, plus, Cp);
    comJacobian(model, minus, Cm);
    const Eigen::Vector3d fd = (Cp * v - Cm * v) / (2 * h);
    const Eigen::Vector3d bias = comAccelerationBias(model, data, vel);
    EXPECT_LT((fd - bias).norm(), tol * (1.0 + bias.norm())) << "com trial " << trial;
  }
}

TEST(WholeBodyIk, AccelerationBiasMatchesFiniteDifferencesOnArm) {
  const RobotModel model = armModel();
  std::mt19937 rng(3);
  checkAccelerationBias(model, {model.requireFrame("ee"), model.requireFrame("link2"), model.requireFrame("base")},
                        rng);
}

TEST(WholeBodyIk, AccelerationBiasMatchesFiniteDifferencesOnHrp4) {
  const RobotModel model = loadRobotModel(kHrp4Urdf);
  std::mt19937 rng(5);
  checkAccelerationBias(model, {model.requireFrame("l_sole"), model.requireFrame("r_sole"),
                                model.requireFrame("torso"), model.requireFrame("r_wrist")},
                        rng);
}

// Sec. III-D tracking law: a single reachable task (planar pose of the end effector, three
// coordinates for three joints) has error e(t) obeying e'' = -K e - B e'.
TEST(WholeBodyIk, TaskErrorFollowsTheTrackingLaw) {
  const RobotModel model = armModel();
  const Configuration q0 = armStart(model);
  WholeBodyIk ik(model, armConfig(), q0);
  holdBaseOnly(ik);
  const double K = 100.0, B = 12.0;  // underdamped (B < 2 sqrt(K)) so that both gains show
  FrameTask& task = ik.leftFoot();
  const Eigen::Isometry3d X0 = eePose(ik, task.frame);
  task.active = true;
  task.yaw_mode = YawMode::kTarget;
  task.weight = planarAxes(1.0);
  task.stiffness.setConstant(K);
  task.damping.setConstant(B);
  task.target_pose_W = X0;
  task.target_pose_W.translation() += Eigen::Vector3d(0.04, 0.0, -0.03);
  task.target_pose_W.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()) * X0.linear();
  task.target_velocity_W.setZero();
  task.target_acceleration_W.setZero();
  const Eigen::Vector3d e0(0.1, 0.04, -0.03);  // (pitch, x, z) errors at t = 0

  // The IK integrates semi-implicitly (v+ = v + vdot dt, q+ = q + v+ dt), a first-order scheme:
  // its trajectory deviates from the continuous one by O(dt max(B, sqrt(K))) = 0.05 of |e0| at
  // most over the transient (a 10% error in K already exceeds it).
  const double tol = 0.05;
  // Tighter: the same semi-implicit recursion run on the task errors directly,
  //   e'+ = e' + dt (-K e - B e'),  e+ = e + dt e'+.
  // The IK follows it up to the curvature of the task map, x(q + v dt) - x(q) - J v dt =
  // O(|v|^2 dt^2) per cycle, which sums to ~1e-3 of |e0| over this transient: tolerance 5e-3.
  const double tol_discrete = 5e-3;
  double worst = 0.0, worst_discrete = 0.0;
  Eigen::Vector3d e_rec = e0, ed_rec = Eigen::Vector3d::Zero();
  for (int k = 1; k <= 300; ++k) {
    ed_rec += kDt * (-K * e_rec - B * ed_rec);
    e_rec += kDt * ed_rec;
    ASSERT_EQ(ik.solve(), IkStatus::kSolved) << toString(ik.qpStatus());
    const double t = k * kDt;
    const Eigen::Isometry3d X = eePose(ik, task.frame);
    const Eigen::AngleAxisd rot(task.target_pose_W.linear() * X.linear().transpose());
    const Eigen::Vector3d rv = rot.angle() * rot.axis();
    const Eigen::Vector3d p = task.target_pose_W.translation() - X.translation();
    const Eigen::Vector3d e(rv.y(), p.x(), p.z());
    for (int a = 0; a < 3; ++a) {
      const double expected = trackingResponse(K, B, e0[a], t);
      worst = std::max(worst, std::abs(e[a] - expected) / std::abs(e0[a]));
      worst_discrete = std::max(worst_discrete, std::abs(e[a] - e_rec[a]) / std::abs(e0[a]));
    }
    EXPECT_LT(std::abs(rv.x()) + std::abs(rv.z()) + std::abs(p.y()), 1e-9) << "left the plane at " << t;
  }
  EXPECT_LT(worst, tol);
  EXPECT_LT(worst_discrete, tol_discrete);
  // And the error vanishes: after 1.5 s the envelope exp(-B t / 2) is 1.2e-4.
  const Eigen::Isometry3d X = eePose(ik, task.frame);
  EXPECT_LT((task.target_pose_W.translation() - X.translation()).norm(), 1e-5);
}

// Drives joint 3 with a posture target beyond its upper limit: the commanded joint must never pass
// q_hi = upper - margin nor the velocity bound ratio * vmax, must reach q_hi and stay there, and
// must travel at the velocity bound (so the velocity constraint was active, not just satisfied).
TEST(WholeBodyIk, JointPositionAndVelocityLimitsHold) {
  const RobotModel model = armModel();
  Configuration q0 = armStart(model);
  WholeBodyIk ik(model, armConfig(), q0);
  holdBaseOnly(ik);
  PostureTask& posture = ik.posture();
  posture.active = true;
  posture.weight.setConstant(10.0);
  posture.stiffness.setConstant(400.0);
  posture.damping.setConstant(40.0);
  posture.target_rad = q0.joints_rad;
  posture.target_rad[2] = model.joints[2].upper_rad + 0.5;
  const IkConfig& c = ik.config();
  const double q_hi = model.joints[2].upper_rad - c.ik_joint_limit_margin_rad;
  const double v_hi = c.ik_velocity_limit_ratio * model.joints[2].velocity_limit_rad_s;
  // The QP enforces its rows to ~1e-9 relative (QpSolverSettings) on accelerations ~1e2 rad/s^2;
  // times dt^2 that is far below 1e-9 rad.
  const double tol = 1e-9;
  double max_speed = 0.0;
  for (int k = 0; k < 400; ++k) {
    ASSERT_EQ(ik.solve(), IkStatus::kSolved);
    const double q = ik.configuration().joints_rad[2];
    const double v = ik.velocity()[6 + 2];
    EXPECT_LE(q, q_hi + tol) << "cycle " << k;
    EXPECT_LE(std::abs(v), v_hi + tol) << "cycle " << k;
    max_speed = std::max(max_speed, std::abs(v));
  }
  EXPECT_NEAR(ik.configuration().joints_rad[2], q_hi, 1e-6);
  EXPECT_NEAR(max_speed, v_hi, 1e-6);
  EXPECT_NEAR(ik.velocity()[6 + 2], 0.0, 1e-6);
}

// Two incompatible targets for the same point, weights w1 >> w2, equal gains: the QP makes J vdot
// the weighted mean of both accelerations, so the rest point is x* = (w1 a + w2 b) / (w1 + w2),
// i.e. |x* - a| / |x* - b| = w2 / w1.
TEST(WholeBodyIk, HeavierTaskWinsAConflictInProportionToWeights) {
  const RobotModel model = armModel();
  const Configuration q0 = armStart(model);
  WholeBodyIk ik(model, armConfig(), q0);
  holdBaseOnly(ik);
  const double w1 = 1000.0, w2 = 10.0;
  const Eigen::Isometry3d X0 = eePose(ik, ik.leftFoot().frame);
  const Eigen::Vector3d a = X0.translation() + Eigen::Vector3d(-0.05, 0.0, 0.0);
  const Eigen::Vector3d b = X0.translation() + Eigen::Vector3d(0.02, 0.0, 0.06);
  auto setup = [&](FrameTask& task, double w, const Eigen::Vector3d& p) {
    task.active = true;
    task.yaw_mode = YawMode::kTarget;
    task.weight = planarAxes(w);
    task.stiffness.setConstant(100.0);
    task.damping.setConstant(20.0);
    task.target_pose_W = X0;  // same orientation for both: the conflict is on position only
    task.target_pose_W.translation() = p;
  };
  setup(ik.leftFoot(), w1, a);
  setup(ik.rightFoot(), w2, b);
  for (int k = 0; k < 600; ++k) ASSERT_EQ(ik.solve(), IkStatus::kSolved);
  const Eigen::Vector3d x = eePose(ik, ik.leftFoot().frame).translation();
  const Eigen::Vector3d expected = (w1 * a + w2 * b) / (w1 + w2);
  // Settled to exp(-10 * 3 s) ~ 1e-13 of the transient; the regularization (1e-6 against task
  // weights >= 10 per coordinate) biases the rest point by < 1e-6 relative: 1e-7 m.
  EXPECT_LT((x - expected).norm(), 1e-7);
  EXPECT_NEAR((x - a).norm() / (x - b).norm(), w2 / w1, 1e-4);
}

// A failed QP (here: a non-finite target, rejected by the solver) keeps the joint targets and is
// counted; the next valid cycle solves again.
TEST(WholeBodyIk, SolverFailureKeepsTargetsAndIsCounted) {
  const RobotModel model = armModel();
  WholeBodyIk ik(model, armConfig(), armStart(model));
  holdBaseOnly(ik);
  ik.posture().active = true;
  ik.posture().target_rad[0] += 0.2;
  ASSERT_EQ(ik.solve(), IkStatus::kSolved);
  const Eigen::VectorXd before = ik.configuration().joints_rad;
  ik.posture().target_rad[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ik.solve(), IkStatus::kSolverFailed);
  EXPECT_EQ(ik.qpStatus(), QpStatus::kInvalidInput);
  EXPECT_EQ(ik.failureCount(), 1);
  EXPECT_EQ(ik.configuration().joints_rad, before);
  ik.posture().target_rad[1] = before[1];
  EXPECT_EQ(ik.solve(), IkStatus::kSolved);
  EXPECT_EQ(ik.failureCount(), 1);
}

// Pelvis upright (Sec. III-D) with its yaw rule: from a tilted, yawed root, the pelvis task alone
// (default gains K = 10, B = 2 sqrt(10)) brings roll and pitch to zero and the yaw to the feet's
// mean yaw (kFeetMean) or leaves it free (kCurrent). The root's angular acceleration is a
// QP variable, so the error follows the critically damped law: after 4 s it is below
// (1 + 4 w) exp(-4 w) = 1.5e-4 of the initial 0.3 rad, w = sqrt(10); tolerance 1e-4 rad.
TEST(WholeBodyIk, PelvisUprightWithFeetMeanOrFreeYaw) {
  const RobotModel model = loadRobotModel(kHrp4Urdf);
  for (YawMode mode : {YawMode::kFeetMean, YawMode::kCurrent}) {
    Configuration q0(model);
    q0.base_orientation_W = Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(-0.15, Eigen::Vector3d::UnitX());
    WholeBodyIk ik(model, IkConfig{}, q0);
    ik.leftFoot().active = false;
    ik.rightFoot().active = false;
    ik.leftFoot().target_pose_W.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    ik.rightFoot().target_pose_W.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    ik.com().active = false;
    ik.chest().active = false;
    ik.posture().active = false;
    ik.pelvis().yaw_mode = mode;
    for (int k = 0; k < 800; ++k) ASSERT_EQ(ik.solve(), IkStatus::kSolved);
    const Eigen::Matrix3d R = ik.configuration().base_orientation_W.toRotationMatrix();
    // Upright: the root's z axis is vertical.
    EXPECT_LT(std::acos(std::min(1.0, R(2, 2))), 1e-4) << static_cast<int>(mode);
    if (mode == YawMode::kFeetMean) {
      const Eigen::Matrix3d expected = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      EXPECT_LT(Eigen::AngleAxisd(R * expected.transpose()).angle(), 1e-4);
    }
    // kCurrent leaves the yaw uncontrolled: levelling about tilted axes shifts it, so no value is
    // asserted for it.
  }
}

// Half-sitting of half_sitting.yaml; a reading error fails the calling test.
Eigen::VectorXd readHalfSitting(const RobotModel& model) {
  Eigen::VectorXd q;
  EXPECT_NO_THROW(q = test_support::readHalfSitting(model));
  return q.size() == model.numJoints() ? q : Eigen::VectorXd::Zero(model.numJoints());
}

// HRP-4 from half-sitting, all default tasks active (paper weights), both feet held by contact
// tasks, CoM target 3 cm to the side: after 1 s of 5 ms cycles the CoM is within 2 mm of the
// target and the soles moved less than 1 mm (position) / 1 mrad.
TEST(WholeBodyIk, Hrp4ShiftsItsComSidewaysWithFeetFixed) {
  const RobotModel model = loadRobotModel(kHrp4Urdf);
  Configuration q0(model);
  q0.base_position_W = Eigen::Vector3d(0.0, 0.0, 0.75);
  q0.joints_rad = readHalfSitting(model);
  WholeBodyIk ik(model, IkConfig{}, q0);
  const Eigen::Isometry3d L0 = eePose(ik, ik.leftFoot().frame);
  const Eigen::Isometry3d R0 = eePose(ik, ik.rightFoot().frame);
  ik.setFootContact(Foot::kLeft, L0, Vector6d::Zero(), false);
  ik.setFootContact(Foot::kRight, R0, Vector6d::Zero(), false);
  const Eigen::Vector3d com_target = centerOfMass(ik.kinematics()) + Eigen::Vector3d(0.0, 0.03, 0.0);
  ik.com().target_position_W = com_target;
  double worst_foot_m = 0.0, worst_foot_rad = 0.0;
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(ik.solve(), IkStatus::kSolved) << toString(ik.qpStatus()) << " at cycle " << k;
    for (const auto& [frame, X0] : {std::pair{ik.leftFoot().frame, L0}, std::pair{ik.rightFoot().frame, R0}}) {
      const Eigen::Isometry3d X = eePose(ik, frame);
      worst_foot_m = std::max(worst_foot_m, (X.translation() - X0.translation()).norm());
      worst_foot_rad = std::max(worst_foot_rad, Eigen::AngleAxisd(X.linear() * X0.linear().transpose()).angle());
    }
  }
  EXPECT_LT((centerOfMass(ik.kinematics()) - com_target).norm(), 0.002);
  EXPECT_LT(worst_foot_m, 0.001);
  EXPECT_LT(worst_foot_rad, 0.001);
  EXPECT_EQ(ik.failureCount(), 0);
}

// The CoM task restricted to the legs and the floating base (paper's code): the columns it may
// use are exactly the base and the twelve joints from the root to the soles, and with the feet
// fixed and the posture target at the start, a sideways CoM shift leaves the neck and arm joints
// where they started (the chest joints serve the chest task, which the base's motion disturbs)
// while the CoM still reaches its target. On "all" the arms help.
TEST(WholeBodyIk, ComTaskOnLegsLeavesUpperBodyJointsAlone) {
  const RobotModel model = loadRobotModel(kHrp4Urdf);
  Configuration q0(model);
  q0.base_position_W = Eigen::Vector3d(0.0, 0.0, 0.75);
  q0.joints_rad = readHalfSitting(model);
  const std::vector<std::string> legs = {"R_HIP_Y", "R_HIP_R", "R_HIP_P", "R_KNEE_P", "R_ANKLE_P", "R_ANKLE_R",
                                         "L_HIP_Y", "L_HIP_R", "L_HIP_P", "L_KNEE_P", "L_ANKLE_P", "L_ANKLE_R"};
  double upper_body_motion_rad[2] = {0.0, 0.0};
  for (int mode = 0; mode < 2; ++mode) {
    IkConfig config;
    config.com_joints = mode == 0 ? "legs" : "all";
    WholeBodyIk ik(model, config, q0);
    if (mode == 0) {
      Eigen::VectorXd expected = Eigen::VectorXd::Zero(model.numVelocities());
      expected.head<6>().setOnes();
      for (const std::string& name : legs) expected[6 + model.jointIndex(name)] = 1.0;
      EXPECT_EQ(ik.com().active_columns, expected);
    }
    const Eigen::Isometry3d L0 = eePose(ik, ik.leftFoot().frame);
    const Eigen::Isometry3d R0 = eePose(ik, ik.rightFoot().frame);
    ik.setFootContact(Foot::kLeft, L0, Vector6d::Zero(), false);
    ik.setFootContact(Foot::kRight, R0, Vector6d::Zero(), false);
    const Eigen::Vector3d com_target = centerOfMass(ik.kinematics()) + Eigen::Vector3d(0.0, 0.03, 0.0);
    ik.com().target_position_W = com_target;
    for (int k = 0; k < 200; ++k) ASSERT_EQ(ik.solve(), IkStatus::kSolved) << "cycle " << k;
    EXPECT_LT((centerOfMass(ik.kinematics()) - com_target).norm(), 0.002) << config.com_joints;
    for (int j = 0; j < model.numJoints(); ++j) {
      const std::string& name = model.joints[j].name;
      if (std::find(legs.begin(), legs.end(), name) != legs.end() || name.rfind("CHEST_", 0) == 0) continue;
      upper_body_motion_rad[mode] =
          std::max(upper_body_motion_rad[mode], std::abs(ik.configuration().joints_rad[j] - q0.joints_rad[j]));
    }
  }
  // Zero up to the solver's round-off: nothing but the posture task (at rest on its target) and
  // the regularization acts on the neck and arms.
  EXPECT_LT(upper_body_motion_rad[0], 1e-9);
  EXPECT_GT(upper_body_motion_rad[1], 1e-4);
}

TEST(WholeBodyIk, RejectsAnUnknownComJointSet) {
  const RobotModel model = armModel();
  IkConfig config = armConfig();
  config.com_joints = "arms";
  try {
    WholeBodyIk ik(model, config, armStart(model));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "WholeBodyIk: com_joints = arms (expected all or legs)");
  }
}

}  // namespace
}  // namespace stairlab
