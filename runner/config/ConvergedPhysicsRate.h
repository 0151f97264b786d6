// The physics rate each engine and plant runs at when no file or override sets
// scene.physics_rate_hz (issue 21: the largest step whose tracking metrics are within 3 % of
// 4 kHz). One table, read by the derivation (runner/experiment/SceneDerivation.cpp) and the bench.
#pragma once

#include <string>

#include "runner/config/PlantConfig.h"

namespace stairlab {

// The plants of docs/findings: "ideal", "realistic", and "rigid" (realistic without the ankle
// bushes, simulation.plant.ankle.ankle_flexibility: false).
inline const char* plantName(const PlantConfig& plant) {
  if (plant.model == PlantModel::kIdeal) return "ideal";
  return plant.ankle.ankle_flexibility ? "realistic" : "rigid";
}

struct ConvergedPhysicsRate {
  const char* engine;  // scene.engine
  const char* plant;   // plantName
  double rate_hz;
  const char* measured;  // what the figure rests on, for the derivation's line
};

// The converged rates of docs/findings/convergence.md (`make findings`,
// scripts/findings_convergence.py: the paper's staircase at 200 Hz to 4 kHz, noise seed 0, 5 ms
// control, each engine's default ankle-bush law): the lowest rate from which every measured rate
// up to 4 kHz has the same falls and steps and DCM, ZMP and CoM rms errors within 3 % of 4 kHz's.
// Each is a whole number of physics steps per 5 ms control period (600 Hz: 3); at another period
// the derivation raises it to the next whole number of steps. No rate converges on Bullet's ideal
// plant (its per-step servo gain: the ZMP error grows with the rate); it keeps 1 kHz, the rate of
// every Bullet figure.
inline constexpr ConvergedPhysicsRate kConvergedPhysicsRates[] = {
    {"bullet", "realistic", 1000.0, "the lowest rate within 3 % of 4 kHz, docs/findings/convergence.md"},
    {"bullet", "rigid", 1000.0, "the lowest rate within 3 % of 4 kHz, docs/findings/convergence.md"},
    {"bullet", "ideal", 1000.0, "no rate is within 3 % of 4 kHz on this plant (docs/findings/convergence.md): Bullet's rate"},
    {"mujoco", "realistic", 600.0, "the lowest rate within 3 % of 4 kHz, docs/findings/convergence.md"},
    {"mujoco", "rigid", 2000.0, "the lowest rate within 3 % of 4 kHz, docs/findings/convergence.md"},
    {"mujoco", "ideal", 2000.0, "the lowest rate within 3 % of 4 kHz, docs/findings/convergence.md"},
};

// The row of (engine, plant); nullptr for an engine not in the table.
inline const ConvergedPhysicsRate* convergedPhysicsRate(const std::string& engine, const PlantConfig& plant) {
  const std::string name = plantName(plant);
  for (const ConvergedPhysicsRate& row : kConvergedPhysicsRates)
    if (engine == row.engine && name == row.plant) return &row;
  return nullptr;
}

}  // namespace stairlab
