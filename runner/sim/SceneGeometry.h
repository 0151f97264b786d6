// The static world both engines build from the scene keys, described once: a ground slab whose top
// is z = 0 and one block per tread k = 1..num_steps, from the ground up to the tread's top
// (StairGeometry, stabilizer/FootstepPlan.h); a tread of zero height adds no block. Boxes are
// axis-aligned in W. Each engine turns them into its own shapes and friction.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "stabilizer/FootstepPlan.h"

namespace stairlab {

struct SceneBox {
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
};

// The ground slab first (40 m x 40 m, 1 m thick), then the treads in order.
std::vector<SceneBox> sceneBoxes(const StairGeometry& stairs);

}  // namespace stairlab
