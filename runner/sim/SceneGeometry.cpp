#include "runner/sim/SceneGeometry.h"

namespace stairlab {

std::vector<SceneBox> sceneBoxes(const StairGeometry& stairs) {
  std::vector<SceneBox> boxes;
  boxes.push_back({{20.0, 20.0, 0.5}, {0.0, 0.0, -0.5}});
  for (int k = 1; k <= stairs.num_steps; ++k) {
    const double x0 = riserX(stairs, k);
    const double depth = k == stairs.num_steps ? stairs.landing_length_m : stairs.step_length_m;
    const double height = k * stairs.step_height_m;
    if (height <= 0.0) continue;
    boxes.push_back({{0.5 * depth, 0.5 * stairs.step_width_m, 0.5 * height}, {x0 + 0.5 * depth, 0.0, 0.5 * height}});
  }
  return boxes;
}

}  // namespace stairlab
