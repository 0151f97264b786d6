#include "runner/sim/PlantBench.h"

#include <chrono>
#include <vector>

#include "runner/common/Statistics.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/sim/SimWorld.h"

namespace stairlab {
namespace {

double medianStepUs(const SceneConfig& scene, const PlantConfig& plant, double seconds, int& steps) {
  const std::unique_ptr<SimWorld> world_ptr = makeSimWorld(defaultUrdfPath(), scene, {}, {}, {}, plant);
  SimWorld& world = *world_ptr;
  const RobotModel model = loadRobotModel(defaultUrdfPath());
  world.reset(halfSittingOnGround(model, loadHalfSitting(model, defaultHalfSittingPath())));
  const int settle = static_cast<int>(0.2 / world.physicsStep());
  for (int k = 0; k < settle; ++k) world.step();
  steps = static_cast<int>(seconds / world.physicsStep());
  std::vector<double> us;
  us.reserve(steps);
  for (int k = 0; k < steps; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    world.step();
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  return quantile(us, 0.5);
}

}  // namespace

PlantStepCost measurePlantStepCost(const SceneConfig& scene, double seconds) {
  PlantStepCost cost;
  PlantConfig realistic;
  realistic.model = PlantModel::kRealistic;
  PlantConfig ideal;  // PlantConfig{} is the realistic plant: the ideal one must be asked for
  ideal.model = PlantModel::kIdeal;
  SceneConfig bullet = scene;
  bullet.engine = "bullet";
  cost.ideal_median_us = medianStepUs(bullet, ideal, seconds, cost.steps);
  cost.realistic_median_us = medianStepUs(bullet, realistic, seconds, cost.steps);
  SceneConfig mujoco = scene;
  mujoco.engine = "mujoco";
  cost.mujoco_ideal_median_us = medianStepUs(mujoco, ideal, seconds, cost.steps);
  return cost;
}

}  // namespace stairlab
