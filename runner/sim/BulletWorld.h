// The simulated world in Bullet (runner/sim/SimWorld.h): HRP-4 as a floating-base btMultiBody on a
// scene, position-controlled like the real robot, with the sensors its controller has (encoders,
// IMU, 6-axis ankle force sensors) and, apart, the ground truth used only for metrics. What it
// shares with MuJoCo's world is in SimWorldBase.h; this is Bullet's part, and the only code that
// includes Bullet.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "runner/sim/SimWorldBase.h"

namespace stairlab {

class BulletWorld : public SimWorldBase {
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

  // Realistic plant with ankle flexibility: deflection of a foot's bush from rest, as a rotation
  // vector in its sole axes [rad], and the torque −K θ − D θ̇ of the ankle on the foot through it
  // [N m] (zero vectors otherwise).
  Eigen::Vector3d ankleDeflection(bool left) const override;
  Eigen::Vector3d ankleBushTorque(bool left) const override;
  void readConfiguration(Configuration& q) const override;
  // Pose in W of a body of simModel(), as Bullet computes it.
  Eigen::Isometry3d bodyPose(int sim_body) const override;
  void setConfiguration(const Configuration& q) override;
  double engineMass_kg() const override;
  Eigen::Vector3d engineCom_W() const override;

 private:
  struct Impl;
  void restartEngine() override;
  void applyServoTargets(const Eigen::VectorXd& targets_rad) override;
  void advance() override;
  void refresh() override;
  void refreshTruth();
  void readJoints(SensorReadings& r) const;
  void readIdealAnkles(SensorReadings& r);
  void readRealisticAnkles(SensorReadings& r);
  void readImu(SensorReadings& r);
  std::unique_ptr<Impl> impl_;
};

}  // namespace stairlab
