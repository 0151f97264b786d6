// Standing configurations by Gauss–Newton on the model's Jacobians: sole frames at given poses,
// the CoM over a given horizontal point, the root link upright, and the rest left at the
// initial posture. Used to place the robot on a scene (e.g. one foot on a step) before a run.
#pragma once

#include <limits>
#include <vector>

#include "stabilizer/Kinematics.h"

namespace stairlab {

struct StanceTarget {
  int frame = -1;
  Eigen::Isometry3d pose_W = Eigen::Isometry3d::Identity();
};

struct StanceResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;  // norm of the weighted task error at the end (m and rad mixed)
};

// Refines `q` in place by damped Gauss-Newton steps, so that directions the tasks leave free keep
// their initial (reference posture) values. Joint limits are respected by clamping each step. Converged when every frame is within 1e-9 of its target.
// A finite `com_z_W` also sets the CoM height.
StanceResult solveStance(const RobotModel& model, const std::vector<StanceTarget>& targets,
                         const Eigen::Vector2d& com_xy_W, Configuration& q, int max_iterations = 200,
                         double com_z_W = std::numeric_limits<double>::quiet_NaN());

}  // namespace stairlab
