// The simulated world in MuJoCo 2.2.2 (runner/sim/SimWorld.h), beside BulletWorld so that a
// result can be checked in a second engine. The MJCF is written at construction from the robot
// model parsed from the URDF (feet as their own bodies, locked joints merged) and the scene keys:
// a free root joint, the ground and stairs as boxes (SceneGeometry.h) listed in contact pairs with
// the robot's colliders (no broad phase), one position servo per joint
// bounded by the URDF effort, force/torque sites at the ankle sensor frames, an IMU site, and for
// the realistic plant the ankle bushes as three passive hinges per foot. What it shares with
// BulletWorld (both plants above the engine: limits, latency, sensor chain and noise) is in
// SimWorldBase.h; this is MuJoCo's part, and the only code that includes MuJoCo.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "runner/sim/SimWorldBase.h"

namespace stairlab {

class MujocoWorld : public SimWorldBase {
 public:
  // Same arguments as BulletWorld's. Throws std::runtime_error naming the URDF when MuJoCo
  // refuses the generated model.
  MujocoWorld(const std::string& urdf_path, const SceneConfig& scene, const SensorNoiseConfig& noise = {},
              const ServoConfig& servo = {}, const std::vector<std::pair<std::string, double>>& locked_joints = {},
              const PlantConfig& plant = {});
  ~MujocoWorld() override;
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;

  Eigen::Vector3d ankleDeflection(bool left) const override;
  Eigen::Vector3d ankleBushTorque(bool left) const override;
  void readConfiguration(Configuration& q) const override;
  Eigen::Isometry3d bodyPose(int sim_body) const override;
  void setConfiguration(const Configuration& q) override;
  double engineMass_kg() const override;
  Eigen::Vector3d engineCom_W() const override;

  // The generated MJCF (for inspection and tests).
  const std::string& mjcf() const { return mjcf_; }

 private:
  struct Impl;
  void restartEngine() override;
  void applyServoTargets(const Eigen::VectorXd& targets_rad) override;
  void advance() override;
  void refresh() override;
  void refreshTruth();
  void readSensors(SensorReadings& r) const;
  Vector6d ankleReading(bool left) const;  // the ankle sensor's noiseless reading now
  Eigen::Vector3d restingImuAcceleration() const;
  std::string mjcf_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stairlab
