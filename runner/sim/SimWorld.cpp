#include "runner/sim/SimWorld.h"

#include <stdexcept>

#include "runner/sim/BulletWorld.h"
#include "runner/sim/MujocoWorld.h"

namespace stairlab {

std::unique_ptr<SimWorld> makeSimWorld(const std::string& urdf_path, const SceneConfig& scene,
                                       const SensorNoiseConfig& noise, const ServoConfig& servo,
                                       const std::vector<std::pair<std::string, double>>& locked_joints,
                                       const PlantConfig& plant) {
  if (scene.engine == "bullet") return std::make_unique<BulletWorld>(urdf_path, scene, noise, servo, locked_joints, plant);
  if (scene.engine == "mujoco") return std::make_unique<MujocoWorld>(urdf_path, scene, noise, servo, locked_joints, plant);
  throw std::invalid_argument("scene.engine: expected 'bullet' or 'mujoco', got '" + scene.engine + "'");
}

}  // namespace stairlab
