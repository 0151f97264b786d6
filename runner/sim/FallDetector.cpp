#include "runner/sim/FallDetector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "runner/sim/SimWorld.h"

namespace stairlab {

std::string FallDetector::fallReason(const GroundTruth& truth, const Eigen::VectorXd& joint_targets_rad) const {
  if (!truth.base_position_W.allFinite() || !joint_targets_rad.allFinite()) return "nan";
  const double surface = surfaceHeightAt(scene_, truth.base_position_W.x());
  if (truth.base_position_W.z() - surface < kFallBaseHeight_m) return "base_low";
  if (tiltFromVertical(truth.base_orientation_W) > kFallBaseTilt_rad) return "base_tilt";
  if (!truth.non_foot_contact.empty()) {
    char where[96];
    const Eigen::Vector3d& p = truth.non_foot_contact_point_W;
    std::snprintf(where, sizeof where, "@(%.3f,%.3f,%.3f)", p.x(), p.y(), p.z());
    return "body_contact:" + truth.non_foot_contact + where;
  }
  return {};
}

}  // namespace stairlab
