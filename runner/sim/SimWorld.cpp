#include "runner/sim/SimWorld.h"

#include <algorithm>
#include <stdexcept>

#include "runner/sim/BulletWorld.h"
#include "runner/sim/MujocoWorld.h"

namespace stairlab {

std::vector<int> pushBodies(const RobotModel& sim_model, const std::vector<Push>& pushes) {
  std::vector<int> bodies;
  for (const Push& p : pushes) {
    const int b = sim_model.bodyIndex(p.link);
    if (b < 0) throw std::invalid_argument("setPushes: link '" + p.link + "' is not a body of the simulated robot");
    bodies.push_back(b);
  }
  return bodies;
}

void clampToJointLimits(const RobotModel& sim_model, const Eigen::VectorXd& targets_rad, Eigen::VectorXd& out) {
  for (int j = 0; j < sim_model.numJoints(); ++j) {
    const auto& joint = sim_model.joints[j];
    out[j] = std::clamp(targets_rad[j], joint.lower_rad, joint.upper_rad);
  }
}

std::unique_ptr<SimWorld> makeSimWorld(const std::string& urdf_path, const SceneConfig& scene,
                                       const SensorNoiseConfig& noise, const ServoConfig& servo,
                                       const std::vector<std::pair<std::string, double>>& locked_joints,
                                       const PlantConfig& plant) {
  if (scene.engine == "bullet") return std::make_unique<BulletWorld>(urdf_path, scene, noise, servo, locked_joints, plant);
  if (scene.engine == "mujoco") return std::make_unique<MujocoWorld>(urdf_path, scene, noise, servo, locked_joints, plant);
  throw std::invalid_argument("scene.engine: expected 'bullet' or 'mujoco', got '" + scene.engine + "'");
}

}  // namespace stairlab
