// Joint position targets clamped into the URDF limits before either world's servos see them, on
// both plants.
#pragma once

#include <Eigen/Dense>

#include "stabilizer/RobotModel.h"

namespace stairlab {

// `targets_rad` (model joint order) clamped to [lower_rad, upper_rad] of each joint of
// `sim_model`, into `out` (sized to the joints). Allocates nothing.
void clampToJointLimits(const RobotModel& sim_model, const Eigen::VectorXd& targets_rad, Eigen::VectorXd& out);

}  // namespace stairlab
