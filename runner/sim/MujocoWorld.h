// The simulated world in MuJoCo 2.2.2 (runner/sim/SimWorld.h), beside BulletWorld so that a
// result can be checked in a second engine. The MJCF is written at construction from the robot
// model parsed from the URDF (feet as their own bodies, locked joints merged) and the scene keys:
// a free root joint, the ground and stairs as boxes, one position servo per joint bounded by the
// URDF effort, force/torque sites at the ankle sensor frames, an IMU site; for the realistic plant
// the ankle bushes as three passive hinges per foot, the command latency and BulletWorld's sensor
// pipeline on the shared models (runner/config/SensorModel.h). The only code that includes MuJoCo.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "runner/sim/SimWorld.h"

namespace stairlab {

class MujocoWorld : public SimWorld {
 public:
  // Same arguments as BulletWorld's. Throws std::runtime_error naming the URDF when MuJoCo
  // refuses the generated model.
  MujocoWorld(const std::string& urdf_path, const SceneConfig& scene, const SensorNoiseConfig& noise = {},
              const ServoConfig& servo = {}, const std::vector<std::pair<std::string, double>>& locked_joints = {},
              const PlantConfig& plant = {});
  ~MujocoWorld() override;
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;

  void reset(const Configuration& q) override;
  void setJointTargets(const Eigen::VectorXd& targets_rad) override;
  void setPushes(const std::vector<Push>& pushes) override;
  void step() override;

  double time() const override { return time_s_; }
  double physicsStep() const override { return dt_; }
  const SensorReadings& sensors() const override { return sensors_; }
  const GroundTruth& truth() const override { return truth_; }
  const PlantConfig& plant() const override { return plant_; }
  bool realistic() const override { return plant_.model == PlantModel::kRealistic; }
  Eigen::Vector3d calibratedGyroBias(double reading_period_s) const override;
  Eigen::Vector3d ankleDeflection(bool left) const override;
  Eigen::Vector3d ankleBushTorque(bool left) const override;
  const RobotModel& simModel() const override { return sim_model_; }
  Configuration configuration() const override;
  void readConfiguration(Configuration& q) const override;
  Eigen::Isometry3d bodyPose(int sim_body) const override;
  void setConfiguration(const Configuration& q) override;
  double engineMass_kg() const override;
  Eigen::Vector3d engineCom_W() const override;

  // The generated MJCF (for inspection and tests).
  const std::string& mjcf() const { return mjcf_; }

 private:
  struct Impl;
  void refresh();
  void refreshTruth();
  void refreshSensors();
  void refreshIdealSensors();
  void refreshRealisticSensors();
  Vector6d ankleReading(bool left) const;  // the ankle sensor's noiseless reading now
  SceneConfig scene_;
  SensorNoiseConfig noise_;
  ServoConfig servo_;
  PlantConfig plant_;
  std::vector<Push> pushes_;
  std::vector<int> push_bodies_;
  RobotModel sim_model_;
  std::string mjcf_;
  double dt_ = 0.001;
  double time_s_ = 0.0;
  SensorReadings sensors_;
  GroundTruth truth_;
  std::mt19937 rng_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stairlab
