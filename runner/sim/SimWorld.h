// The simulated world as the closed loop, the stand and the metrics see it, whatever engine runs
// it (`scene.engine`: Bullet or MuJoCo): HRP-4 position-controlled on a scene, the sensors its
// controller has (encoders, IMU, 6-axis ankle force sensors) and, apart, the ground truth used
// only for metrics. Each engine's implementation is the only file that includes that engine; what
// the two share is written once in SimWorldBase.h.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "runner/config/PlantConfig.h"
#include "runner/config/Push.h"
#include "runner/config/SceneConfig.h"
#include "stabilizer/Kinematics.h"
#include "stabilizer/RobotModel.h"

namespace stairlab {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// What the controller may see, as the real robot's sensors report it.
struct SensorReadings {
  double time_s = 0.0;
  Eigen::VectorXd joint_positions_rad;     // model joint order
  Eigen::VectorXd joint_velocities_rad_s;
  Eigen::Quaterniond imu_orientation_W = Eigen::Quaterniond::Identity();  // IMU frame in W
  Eigen::Vector3d imu_angular_velocity = Eigen::Vector3d::Zero();         // rad/s, IMU frame
  Eigen::Vector3d imu_linear_acceleration = Eigen::Vector3d::Zero();      // proper, m/s^2, IMU frame
  // Wrench [torque; force] exerted by the ground on the foot below each ankle sensor, about the
  // sensor frame origin, in the sensor frame; the static weight of the foot below is removed.
  Vector6d left_ankle_wrench = Vector6d::Zero();
  Vector6d right_ankle_wrench = Vector6d::Zero();
};

// Angle between a frame's z axis and the vertical [rad]: the tilt (roll and pitch together) that
// the fall detector, the lean metric and the trace read off the base orientation.
inline double tiltFromVertical(const Eigen::Quaterniond& orientation_W) {
  return std::acos(std::clamp((orientation_W * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
}

// Ground truth, for metrics only: never given to the controller.
struct GroundTruth {
  Eigen::Vector3d base_position_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond base_orientation_W = Eigen::Quaterniond::Identity();
  Eigen::Vector3d base_velocity_W = Eigen::Vector3d::Zero();  // root link origin
  Eigen::Vector3d base_angular_velocity_W = Eigen::Vector3d::Zero();
  // Contact wrench of the world on each foot from the engine's contacts, [torque about the sole
  // frame origin; force], in W.
  Vector6d left_contact_wrench_W = Vector6d::Zero();
  Vector6d right_contact_wrench_W = Vector6d::Zero();
  int left_contact_points = 0;
  int right_contact_points = 0;
  std::string non_foot_contact;  // name of a non-foot link touching the world, or empty
  Eigen::Vector3d non_foot_contact_point_W = Eigen::Vector3d::Zero();
  Eigen::VectorXd joint_torques_nm;  // motor torques applied over the last step
};

class SimWorld {
 public:
  virtual ~SimWorld() = default;

  // Places the robot at rest in configuration q (joint order of the controller's model) and sets
  // the servo targets to its joint angles.
  virtual void reset(const Configuration& q) = 0;
  // Joint position targets (rad), clamped into the joint limits; held until the next call.
  virtual void setJointTargets(const Eigen::VectorXd& targets_rad) = 0;
  // External pushes, replacing any earlier list. Throws std::invalid_argument naming the link
  // when a push's link is not a body of simModel().
  virtual void setPushes(const std::vector<Push>& pushes) = 0;
  // Advances one physics step (physicsStep()) and refreshes sensors and ground truth.
  virtual void step() = 0;

  virtual double time() const = 0;
  virtual double physicsStep() const = 0;
  virtual const SensorReadings& sensors() const = 0;
  virtual const GroundTruth& truth() const = 0;
  virtual const PlantConfig& plant() const = 0;
  virtual bool realistic() const = 0;
  // What a gyro calibration at rest before the run measured, one reading per reading_period_s
  // (RealisticSensorChain::gyroCalibration); zero on the ideal plant, whose gyro has no bias.
  virtual Eigen::Vector3d calibratedGyroBias(double reading_period_s) const = 0;
  // Realistic plant with ankle flexibility: deflection of a foot's bush from rest, as a rotation
  // vector in its sole axes [rad], and the torque of the ankle on the foot through it [N m]
  // (zero vectors otherwise).
  virtual Eigen::Vector3d ankleDeflection(bool left) const = 0;
  virtual Eigen::Vector3d ankleBushTorque(bool left) const = 0;
  // The simulated robot's own model: the controller's bodies plus the feet as separate bodies.
  virtual const RobotModel& simModel() const = 0;
  // Current configuration in the controller's convention (root link frame, joint angles).
  virtual Configuration configuration() const = 0;
  virtual void readConfiguration(Configuration& q) const = 0;
  // Pose in W of a body of simModel(), as the engine computes it.
  virtual Eigen::Isometry3d bodyPose(int sim_body) const = 0;
  // Sets the configuration without stepping (for kinematics comparisons).
  virtual void setConfiguration(const Configuration& q) = 0;
  // The robot's mass [kg] and centre of mass in W [m] as the engine holds them (its own bodies,
  // not simModel()'s), at the configuration last set or stepped.
  virtual double engineMass_kg() const = 0;
  virtual Eigen::Vector3d engineCom_W() const = 0;
};

// The world of `scene.engine` ("bullet" or "mujoco"), with the arguments of BulletWorld's
// constructor. Throws std::invalid_argument for another engine name.
std::unique_ptr<SimWorld> makeSimWorld(const std::string& urdf_path, const SceneConfig& scene,
                                       const SensorNoiseConfig& noise = {}, const ServoConfig& servo = {},
                                       const std::vector<std::pair<std::string, double>>& locked_joints = {},
                                       const PlantConfig& plant = {});

}  // namespace stairlab
