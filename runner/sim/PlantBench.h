// Per-step physics cost of the ideal and the realistic plant, and of the ideal plant in MuJoCo, side by side (`stairlab bench`): the
// same HRP-4 held at half-sitting by its servos on the same scene, timed step by step.
#pragma once

#include "runner/config/SceneConfig.h"

namespace stairlab {

struct PlantStepCost {
  double ideal_median_us = 0.0;
  double realistic_median_us = 0.0;  // default realistic plant (bushes, servo model, sensor models)
  double mujoco_ideal_median_us = 0.0;  // the ideal plant in MuJoCo (scene.engine: mujoco)
  int steps = 0;                     // timed steps per plant
};

// Stands `seconds` of simulated time on each plant after 0.2 s to settle; wall-clock medians.
PlantStepCost measurePlantStepCost(const SceneConfig& scene, double seconds = 1.0);

}  // namespace stairlab
