#include "runner/sim/SimWorldBase.h"

#include <stdexcept>

#include "runner/sim/IdealSensors.h"
#include "runner/sim/JointLimits.h"

namespace stairlab {
namespace {

std::vector<int> pushBodies(const RobotModel& sim_model, const std::vector<Push>& pushes) {
  std::vector<int> bodies;
  for (const Push& p : pushes) {
    const int b = sim_model.bodyIndex(p.link);
    if (b < 0) throw std::invalid_argument("setPushes: link '" + p.link + "' is not a body of the simulated robot");
    bodies.push_back(b);
  }
  return bodies;
}

}  // namespace

SimWorldBase::SimWorldBase(const std::string& urdf_path, const SceneConfig& scene, const SensorNoiseConfig& noise,
                           const ServoConfig& servo, const std::vector<std::pair<std::string, double>>& locked_joints,
                           const PlantConfig& plant)
    : scene_(scene),
      noise_(noise),
      servo_(servo),
      plant_(plant),
      sim_model_(loadRobotModel(urdf_path, RobotModelOptions{{"l_foot", "r_foot"}, locked_joints})),
      frames_(findSimFrames(sim_model_, urdf_path)),
      dt_(1.0 / scene.physics_rate_hz),
      rng_(noise.noise_seed) {
  const int n = sim_model_.numJoints();
  sensors_.joint_positions_rad = Eigen::VectorXd::Zero(n);
  sensors_.joint_velocities_rad_s = Eigen::VectorXd::Zero(n);
  truth_.joint_torques_nm = Eigen::VectorXd::Zero(n);
  commanded_targets_ = Eigen::VectorXd::Zero(n);
  if (realistic()) {
    target_delay_.start(plant_.servo.command_latency_s, dt_, Eigen::VectorXd::Zero(n));
    fresh_ = sensors_;
    sensor_chain_.start(plant_.sensors, dt_, sensors_, rng_);
  }
}

void SimWorldBase::reset(const Configuration& q) {
  restartEngine();
  setJointTargets(q.joints_rad);
  if (realistic()) {
    target_delay_.fill(commanded_targets_);
    applyServoTargets(commanded_targets_);
    sensor_chain_.restart();
  }
  setConfiguration(q);
  time_s_ = 0.0;
  refresh();
}

void SimWorldBase::setJointTargets(const Eigen::VectorXd& targets_rad) {
  clampToJointLimits(sim_model_, targets_rad, commanded_targets_);
  if (!realistic()) applyServoTargets(commanded_targets_);
}

void SimWorldBase::setPushes(const std::vector<Push>& pushes) {
  push_bodies_ = pushBodies(sim_model_, pushes);
  pushes_ = pushes;
}

void SimWorldBase::step() {
  if (realistic()) applyServoTargets(target_delay_.push(commanded_targets_));
  advance();
  time_s_ += dt_;
  refresh();
}

Eigen::Vector3d SimWorldBase::calibratedGyroBias(double reading_period_s) const {
  if (!realistic()) return Eigen::Vector3d::Zero();
  return sensor_chain_.gyroCalibration(noise_.noise_seed, reading_period_s);
}

Configuration SimWorldBase::configuration() const {
  Configuration q(sim_model_);
  readConfiguration(q);
  return q;
}

void SimWorldBase::publishIdealReadings() {
  addIdealSensorNoise(noise_, rng_, sensors_);
  sensors_.time_s = time_s_;
}

void SimWorldBase::publishRealisticReadings() { sensors_ = sensor_chain_.update(fresh_, time_s_, noise_); }

Eigen::Isometry3d SimWorldBase::framePose(int frame) const {
  const RobotModel::Frame& f = sim_model_.frames[frame];
  return bodyPose(f.body) * f.X_body_frame;
}

Eigen::Vector3d SimWorldBase::footRotationFromRest(int foot_body) const {
  const auto& body = sim_model_.bodies[foot_body];
  const Eigen::Matrix3d R_rest = bodyPose(body.parent).linear() * body.X_parent_body.linear();
  const Eigen::AngleAxisd relative(R_rest.transpose() * bodyPose(foot_body).linear());
  return relative.angle() * relative.axis();
}

}  // namespace stairlab
