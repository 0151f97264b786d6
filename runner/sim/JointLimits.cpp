#include "runner/sim/JointLimits.h"

#include <algorithm>

namespace stairlab {

void clampToJointLimits(const RobotModel& sim_model, const Eigen::VectorXd& targets_rad, Eigen::VectorXd& out) {
  for (int j = 0; j < sim_model.numJoints(); ++j) {
    const auto& joint = sim_model.joints[j];
    out[j] = std::clamp(targets_rad[j], joint.lower_rad, joint.upper_rad);
  }
}

}  // namespace stairlab
