// Worlds the engine tests share: flat ground in a given engine, and the realistic plant named
// explicitly (it is the default too, but these tests are about it whatever the default).
#pragma once

#include <string>

#include "runner/config/PlantConfig.h"
#include "runner/config/SceneConfig.h"

namespace stairlab {

inline SceneConfig flatScene(const std::string& engine) {
  SceneConfig s;
  s.num_steps = 0;
  s.engine = engine;
  return s;
}

inline PlantConfig realisticPlant() {
  PlantConfig p;
  p.model = PlantModel::kRealistic;
  return p;
}

}  // namespace stairlab
