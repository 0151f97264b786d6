// The standing posture every run starts from, read from a YAML map joint name -> rad
// (assets/hrp4/half_sitting.yaml), and its placement on a scene.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "runner/config/SceneConfig.h"
#include "stabilizer/FootstepPlan.h"
#include "stabilizer/Kinematics.h"
#include "stabilizer/StancePosture.h"

namespace stairlab {

// Joint angles in model order. Throws a one-line error naming the file and the joint when a joint
// is missing, unknown, not a number or outside its limits.
Eigen::VectorXd loadHalfSitting(const RobotModel& model, const std::string& yaml_path);

// Half-sitting with the root link upright and placed so that both soles rest flat on the ground
// under the origin (feet centred on x = x_m, y symmetric about 0).
Configuration halfSittingOnGround(const RobotModel& model, const Eigen::VectorXd& half_sitting, double x_m = 0.0);

// The start of a run: half-sitting with the soles on the plan's first two contacts and the CoM over
// their middle, `com_height_m` above it, solved by solveStance (200 iterations) from half-sitting on
// the ground. `q` holds the result; `converged` false means the model cannot stand there (a CoM
// height its bent legs do not reach within the joint limits).
StanceResult placeAtPlanStart(const RobotModel& model, const Eigen::VectorXd& half_sitting, const FootstepPlan& plan,
                              double com_height_m, Configuration& q);

// The half-sitting angles of `joints` (names), read from the same file: what `robot.locked_joints`
// holds them at. Throws a one-line error naming the file and a joint it lacks.
std::vector<std::pair<std::string, double>> halfSittingAngles(const std::vector<std::string>& joints,
                                                              const std::string& yaml_path);

std::string defaultUrdfPath();
std::string defaultHalfSittingPath();

}  // namespace stairlab
