// Clearance of a robot's collision capsule from the staircase (StairGeometry, the blocks both
// engines build: runner/sim/SceneGeometry.h): how far a shank passes from the nosings and risers
// (issue 22: the stance shank meets the next nosing above the paper's rise). Pure geometry; the
// staircase is taken as a prism along y, so the capsule is assumed within its width.
#pragma once

#include <Eigen/Core>

#include "stabilizer/FootstepPlan.h"

namespace stairlab {

struct StairClearance {
  // Distance from the capsule's surface to the nearest solid of the staircase [m]; -radius when
  // its axis touches or enters one (the depth of a penetration is not measured).
  double clearance_m = 0.0;
  int tread = 0;  // the nearest solid: 0 the ground, k = 1..num_steps the block under tread k
};

// Capsule of axis a_W-b_W (a sphere when a_W == b_W) and radius radius_m in W against the ground
// (z <= 0) and the blocks of tread k = 1..num_steps (x in [riserX(k), riserX(k) + its depth],
// z in [0, treadHeight(k)]). Allocation-free.
StairClearance capsuleStairClearance(const StairGeometry& stairs, const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W,
                                     double radius_m);

// Distance in the x-z plane from segment a-b to the closed rectangle [x0, x1] x [z0, z1]; 0 when
// they meet.
double segmentRectangleDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double x0, double x1, double z0,
                                double z1);

}  // namespace stairlab
