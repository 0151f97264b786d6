// What Bullet's and MuJoCo's worlds share, written once: the configuration they are built from, the
// simulated model and the frames they read, the clock, the readings and the ground truth, the
// pushes, and the plant above the engine: targets clamped into the joint limits, the realistic
// plant's command latency and sensor chain, the ideal plant's sensor noise. A world derives from it
// and supplies what only its engine does (the hooks below); reset() and step() run the same
// sequence in both.
#pragma once

#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "runner/sim/DelayLine.h"
#include "runner/sim/RealisticSensorChain.h"
#include "runner/sim/SimFrames.h"
#include "runner/sim/SimWorld.h"

namespace stairlab {

class SimWorldBase : public SimWorld {
 public:
  // restartEngine(), the targets of q (realistic plant: the latency line filled with them and the
  // sensor filters restarted), setConfiguration(q), time 0, refresh().
  void reset(const Configuration& q) final;
  // Clamped into the joint limits; the ideal plant's servos take them now, the realistic plant's
  // plant.servo.command_latency_s later (in whole physics steps).
  void setJointTargets(const Eigen::VectorXd& targets_rad) final;
  void setPushes(const std::vector<Push>& pushes) final;
  // Realistic plant: the servos get the targets of command_latency_s ago; then advance(), the
  // clock, refresh().
  void step() final;

  double time() const final { return time_s_; }
  double physicsStep() const final { return dt_; }
  const SensorReadings& sensors() const final { return sensors_; }
  const GroundTruth& truth() const final { return truth_; }
  const PlantConfig& plant() const final { return plant_; }
  bool realistic() const final { return plant_.model == PlantModel::kRealistic; }
  Eigen::Vector3d calibratedGyroBias(double reading_period_s) const final;
  const RobotModel& simModel() const final { return sim_model_; }
  Configuration configuration() const final;

 protected:
  // Loads the simulated model from `urdf_path` (feet as their own bodies, `locked_joints` welded),
  // finds its frames (findSimFrames) and, for the realistic plant, starts the command latency and
  // the sensor chain (its offsets are the first draws of the noise_seed generator). The derived
  // constructor builds its engine and ends with reset(Configuration(sim_model_)).
  SimWorldBase(const std::string& urdf_path, const SceneConfig& scene, const SensorNoiseConfig& noise,
               const ServoConfig& servo, const std::vector<std::pair<std::string, double>>& locked_joints,
               const PlantConfig& plant);

  // The engine's part. restartEngine: a new run, forget the state of the last (first in reset).
  // applyServoTargets: the servos track `targets_rad` (clamped, model joint order) from the next
  // physics step. advance: one physics step of dt_ with the active pushes (forEachActivePush).
  // refresh: truth_ and the readings at time_s_, through publishIdealReadings() or
  // publishRealisticReadings().
  virtual void restartEngine() = 0;
  virtual void applyServoTargets(const Eigen::VectorXd& targets_rad) = 0;
  virtual void advance() = 0;
  virtual void refresh() = 0;

  // Ideal plant: `sensors_`, which the engine filled with this step's noiseless readings, gets the
  // ideal sensor noise (IdealSensors.h) and the time stamp.
  void publishIdealReadings();
  // Realistic plant: `fresh_`, which the engine filled with this step's true readings, goes
  // through the sensor chain; `sensors_` becomes the reading of sensor_latency_s ago.
  void publishRealisticReadings();

  bool flexibleAnkles() const { return realistic() && plant_.ankle.ankle_flexibility; }
  // Pose in W of a frame of simModel(), from the engine's bodyPose().
  Eigen::Isometry3d framePose(int frame) const;
  // The rotation of a foot from its rest pose on its parent (the ankle) as a rotation vector in the
  // foot's axes [rad]: the deflection of its bush.
  Eigen::Vector3d footRotationFromRest(int foot_body) const;
  // Calls apply(push, sim_body) for each push active at time_s_, in list order.
  template <class F>
  void forEachActivePush(F&& apply) const {
    for (size_t i = 0; i < pushes_.size(); ++i)
      if (pushes_[i].activeAt(time_s_)) apply(pushes_[i], push_bodies_[i]);
  }

  const SceneConfig scene_;
  const SensorNoiseConfig noise_;
  const ServoConfig servo_;
  const PlantConfig plant_;
  const RobotModel sim_model_;
  const SimFrames frames_;
  const double dt_;
  double time_s_ = 0.0;
  SensorReadings sensors_;
  GroundTruth truth_;
  SensorReadings fresh_;  // realistic plant: this step's true readings, then noisy

 private:
  std::mt19937 rng_;
  std::vector<Push> pushes_;
  std::vector<int> push_bodies_;               // sim body of each push's link
  Eigen::VectorXd commanded_targets_;          // the last setJointTargets, clamped
  DelayLine<Eigen::VectorXd> target_delay_;    // realistic plant: targets of the last physics steps
  RealisticSensorChain sensor_chain_;          // realistic plant: filters, offsets, noise, latency
};

}  // namespace stairlab
