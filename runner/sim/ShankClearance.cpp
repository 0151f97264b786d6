#include "runner/sim/ShankClearance.h"

#include <limits>

#include "runner/sim/SimWorld.h"
#include "stabilizer/StairClearance.h"

namespace stairlab {

ShankClearance::ShankClearance(const RobotModel& sim_model, const StairGeometry& stairs) : stairs_(stairs) {
  for (const bool left : {true, false}) {
    const int frame = sim_model.frameIndex(left ? "L_KNEE_P_LINK" : "R_KNEE_P_LINK");
    if (frame < 0) continue;
    const RobotModel::Frame& f = sim_model.frames[frame];
    for (const CollisionShape& s : sim_model.collisions) {
      if (s.body != f.body || s.type == CollisionShape::Type::kBox) continue;
      const double half = s.type == CollisionShape::Type::kCylinder ? 0.5 * s.length_m : 0.0;
      capsules_.push_back({s.body, s.X_body_shape * Eigen::Vector3d(0, 0, -half),
                           s.X_body_shape * Eigen::Vector3d(0, 0, half), s.radius_m, left});
    }
  }
}

ShankClearance::Reading ShankClearance::measure(const SimWorld& world) const {
  Reading r;
  r.left_m = r.right_m = std::numeric_limits<double>::infinity();
  for (const Capsule& c : capsules_) {
    const Eigen::Isometry3d X = world.bodyPose(c.body);
    const StairClearance s = capsuleStairClearance(stairs_, X * c.a_B, X * c.b_B, c.radius_m);
    double& best = c.left ? r.left_m : r.right_m;
    if (s.clearance_m < best) {
      best = s.clearance_m;
      (c.left ? r.left_tread : r.right_tread) = s.tread;
    }
  }
  return r;
}

}  // namespace stairlab
