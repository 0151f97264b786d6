// Forward kinematics, frame and CoM Jacobians of the HRP-4 model, against independent computations:
// central finite differences of the pose (Jacobians) and a direct mass-weighted sum (CoM).
#include <random>

#include <gtest/gtest.h>

#include "stabilizer/Kinematics.h"

namespace stairlab {
namespace {

const std::string kUrdf = std::string(STAIRLAB_SOURCE_DIR) + "/assets/hrp4/hrp4.urdf";

Configuration randomConfiguration(const RobotModel& model, std::mt19937& rng) {
  Configuration q(model);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  q.base_position_W = Eigen::Vector3d(u(rng), u(rng), 0.8 + 0.1 * u(rng));
  q.base_orientation_W = Eigen::Quaterniond(1.0, 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)).normalized();
  for (int j = 0; j < model.numJoints(); ++j) {
    const auto& joint = model.joints[j];
    q.joints_rad[j] = joint.lower_rad + 0.5 * (u(rng) + 1.0) * (joint.upper_rad - joint.lower_rad);
  }
  return q;
}

// Rotation vector of R_b R_a^T (small): the world-frame angular displacement from a to b.
Eigen::Vector3d rotationDifference(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb) {
  const Eigen::AngleAxisd aa(Rb * Ra.transpose());
  return aa.angle() * aa.axis();
}

TEST(Kinematics, FrameJacobianMatchesFiniteDifferences) {
  const RobotModel model = loadRobotModel(kUrdf);
  KinematicsData data(model), plus(model), minus(model);
  std::mt19937 rng(42);
  const int nv = model.numVelocities();
  Eigen::MatrixXd J(6, nv);
  const double h = 1e-6;  // central differences: truncation O(h^2) ~ 1e-12, round-off ~ eps/h ~ 1e-10
  for (int trial = 0; trial < 10; ++trial) {
    const Configuration q = randomConfiguration(model, rng);
    forwardKinematics(model, q, data);
    for (const char* name : {"l_sole", "r_sole", "imu", "LeftFootForceSensor", "r_wrist"}) {
      const int frame = model.requireFrame(name);
      frameJacobian(model, data, frame, J);
      for (int k = 0; k < nv; ++k) {
        Eigen::VectorXd v = Eigen::VectorXd::Zero(nv);
        v[k] = 1.0;
        Configuration qp(model), qm(model);
        integrateConfiguration(q, v, h, qp);
        integrateConfiguration(q, v, -h, qm);
        forwardKinematics(model, qp, plus);
        forwardKinematics(model, qm, minus);
        const Eigen::Isometry3d Xp = framePose(model, plus, frame), Xm = framePose(model, minus, frame);
        const Eigen::Vector3d lin = (Xp.translation() - Xm.translation()) / (2 * h);
        const Eigen::Vector3d ang = rotationDifference(Xm.linear(), Xp.linear()) / (2 * h);
        EXPECT_LT((J.col(k).head<3>() - ang).norm(), 1e-6) << name << " column " << k;
        EXPECT_LT((J.col(k).tail<3>() - lin).norm(), 1e-6) << name << " column " << k;
      }
    }
  }
}

TEST(Kinematics, ComJacobianMatchesFiniteDifferences) {
  const RobotModel model = loadRobotModel(kUrdf);
  KinematicsData data(model), plus(model), minus(model);
  std::mt19937 rng(7);
  const int nv = model.numVelocities();
  Eigen::MatrixXd J(3, nv);
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Configuration q = randomConfiguration(model, rng);
    forwardKinematics(model, q, data);
    comJacobian(model, data, J);
    for (int k = 0; k < nv; ++k) {
      Eigen::VectorXd v = Eigen::VectorXd::Zero(nv);
      v[k] = 1.0;
      Configuration qp(model), qm(model);
      integrateConfiguration(q, v, h, qp);
      integrateConfiguration(q, v, -h, qm);
      forwardKinematics(model, qp, plus);
      forwardKinematics(model, qm, minus);
      const Eigen::Vector3d fd = (centerOfMass(plus) - centerOfMass(minus)) / (2 * h);
      EXPECT_LT((J.col(k) - fd).norm(), 1e-6) << "column " << k;
    }
  }
}

// The CoM is the mass-weighted sum of every URDF link's CoM: computed here from an unmerged model
// (every fixed link kept as its own body), so the fixed-joint merge is checked too.
TEST(Kinematics, ComEqualsMassWeightedSumOfUnmergedLinks) {
  const RobotModel merged = loadRobotModel(kUrdf);
  RobotModelOptions keep_all;
  for (const auto& frame : merged.frames)
    if (merged.bodyIndex(frame.name) < 0) keep_all.keep_fixed_links.push_back(frame.name);
  const RobotModel unmerged = loadRobotModel(kUrdf, keep_all);
  ASSERT_GT(unmerged.bodies.size(), merged.bodies.size());
  ASSERT_NEAR(unmerged.mass_kg, merged.mass_kg, 1e-12);
  KinematicsData dm(merged), du(unmerged);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Configuration q = randomConfiguration(merged, rng);
    forwardKinematics(merged, q, dm);
    forwardKinematics(unmerged, q, du);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (size_t b = 0; b < unmerged.bodies.size(); ++b) sum += unmerged.bodies[b].mass_kg * du.com_W[b];
    sum /= unmerged.mass_kg;
    EXPECT_LT((centerOfMass(dm) - sum).norm(), 1e-12);  // same arithmetic up to reassociation
    for (const char* name : {"l_sole", "r_sole", "imu"}) {
      const Eigen::Isometry3d a = framePose(merged, dm, merged.requireFrame(name));
      const Eigen::Isometry3d b = framePose(unmerged, du, unmerged.requireFrame(name));
      EXPECT_LT((a.matrix() - b.matrix()).norm(), 1e-12) << name;
    }
  }
}

}  // namespace
}  // namespace stairlab
