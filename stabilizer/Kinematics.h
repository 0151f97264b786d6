// Forward kinematics, frame Jacobians, CoM and CoM Jacobian of a RobotModel: free functions over
// (model, configuration) writing into a preallocated KinematicsData (Pinocchio's Model/Data split).
// Conventions (CONVENTIONS.md): twists [angular; linear] in the world frame W; generalized velocity
// v = [base angular velocity W (3); base origin velocity W (3); joint velocities (n)].
#pragma once

#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "stabilizer/RobotModel.h"

namespace stairlab {

// Floating-base configuration: root body pose in W and joint angles (model joint order).
struct Configuration {
  Eigen::Vector3d base_position_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond base_orientation_W = Eigen::Quaterniond::Identity();
  Eigen::VectorXd joints_rad;

  Configuration() = default;
  explicit Configuration(const RobotModel& model) : joints_rad(Eigen::VectorXd::Zero(model.numJoints())) {}
};

// Results of forwardKinematics(); sized once for a model.
struct KinematicsData {
  std::vector<Eigen::Isometry3d> X_W_body;  // body frames in W
  std::vector<Eigen::Vector3d> com_W;       // per-body CoM in W
  Eigen::Vector3d com_total_W = Eigen::Vector3d::Zero();

  explicit KinematicsData(const RobotModel& model)
      : X_W_body(model.bodies.size(), Eigen::Isometry3d::Identity()),
        com_W(model.bodies.size(), Eigen::Vector3d::Zero()) {}
};

// Body poses and CoM for configuration q. Allocation-free.
void forwardKinematics(const RobotModel& model, const Configuration& q, KinematicsData& data);

// Pose of a frame in W (after forwardKinematics).
Eigen::Isometry3d framePose(const RobotModel& model, const KinematicsData& data, int frame);

// 6 x (6 + n) Jacobian of a frame, rows [angular; linear velocity of the frame origin], in W.
void frameJacobian(const RobotModel& model, const KinematicsData& data, int frame,
                   Eigen::Ref<Eigen::MatrixXd> J);

// Jacobian of a point fixed on a body (given in W at the current configuration), 3 x (6 + n).
void pointJacobian(const RobotModel& model, const KinematicsData& data, int body,
                   const Eigen::Vector3d& p_W, Eigen::Ref<Eigen::MatrixXd> J);

// Whole-body CoM in W and its 3 x (6 + n) Jacobian.
inline const Eigen::Vector3d& centerOfMass(const KinematicsData& data) { return data.com_total_W; }
void comJacobian(const RobotModel& model, const KinematicsData& data, Eigen::Ref<Eigen::MatrixXd> J);

// Configuration advanced by generalized velocity v over dt (base rotation by the exponential map).
void integrateConfiguration(const Configuration& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                            double dt, Configuration& out);

}  // namespace stairlab
