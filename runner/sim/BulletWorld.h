// The simulated world in Bullet (runner/sim/SimWorld.h): HRP-4 as a floating-base btMultiBody on a
// scene, position-controlled like the real robot, with the sensors its controller has (encoders,
// IMU, 6-axis ankle force sensors) and, apart, the ground truth used only for metrics. The only
// code that includes Bullet.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "runner/sim/SimWorld.h"

namespace stairlab {

class BulletWorld : public SimWorld {
 public:
  // Loads the robot from `urdf_path` (feet kept as separate links behind the ankle sensors).
  // `locked_joints` (name, rad) are welded at those angles, as in the controller's model.
  // `plant` chooses the ideal plant (rigid feet, `servo`, ideal sensors plus `noise`) or the
  // realistic one (ankle flexibility, continuous-time servos, sensor models; `servo` unused).
  BulletWorld(const std::string& urdf_path, const SceneConfig& scene, const SensorNoiseConfig& noise = {},
              const ServoConfig& servo = {}, const std::vector<std::pair<std::string, double>>& locked_joints = {},
              const PlantConfig& plant = {});
  ~BulletWorld() override;
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  // Places the robot at rest in configuration q (joint order of the controller's model) and sets
  // the servo targets to its joint angles.
  void reset(const Configuration& q) override;
  // Joint position targets (rad), clamped into the joint limits; held until the next call (the
  // realistic plant's servos see them plant.servo.command_latency_s later).
  void setJointTargets(const Eigen::VectorXd& targets_rad) override;
  // External pushes, replacing any earlier list (both plants). Throws std::invalid_argument
  // naming the link when a push's link is not a body of simModel().
  void setPushes(const std::vector<Push>& pushes) override;
  // Advances one physics step (1 / physics_rate_hz) and refreshes sensors and ground truth.
  void step() override;

  double time() const override { return time_s_; }
  double physicsStep() const override { return dt_; }
  // The readings the controller gets now (the realistic plant's are plant.sensors.sensor_latency_s old).
  const SensorReadings& sensors() const override { return sensors_; }
  const PlantConfig& plant() const override { return plant_; }
  bool realistic() const override { return plant_.model == PlantModel::kRealistic; }
  Eigen::Vector3d calibratedGyroBias(double reading_period_s) const override;
  // Realistic plant with ankle flexibility: deflection of a foot's bush from rest, as a rotation
  // vector in its sole axes [rad], and the torque −K θ − D θ̇ of the ankle on the foot through it
  // [N m] (zero vectors otherwise).
  Eigen::Vector3d ankleDeflection(bool left) const override;
  Eigen::Vector3d ankleBushTorque(bool left) const override;
  const GroundTruth& truth() const override { return truth_; }
  // The simulated robot's own model: the controller's bodies plus the feet as separate bodies.
  const RobotModel& simModel() const override { return sim_model_; }
  // Current configuration in the controller's convention (root link frame, joint angles).
  Configuration configuration() const override;
  void readConfiguration(Configuration& q) const override;  // same, into a preallocated configuration
  // Pose in W of a body of simModel(), as Bullet computes it.
  Eigen::Isometry3d bodyPose(int sim_body) const override;
  // Sets the configuration without stepping (for kinematics comparisons).
  void setConfiguration(const Configuration& q) override;
  double engineMass_kg() const override;
  Eigen::Vector3d engineCom_W() const override;

 private:
  struct Impl;
  void refresh();
  void refreshTruth();
  void refreshIdealSensors();
  void refreshRealisticSensors();
  void updateAnkleDeflections();
  void applyMotorTargets(const Eigen::VectorXd& targets_rad);
  SceneConfig scene_;
  SensorNoiseConfig noise_;
  ServoConfig servo_;
  PlantConfig plant_;
  std::vector<Push> pushes_;
  std::vector<int> push_bodies_;
  RobotModel sim_model_;
  double dt_ = 0.001;
  double time_s_ = 0.0;
  SensorReadings sensors_;
  GroundTruth truth_;
  std::mt19937 rng_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stairlab
