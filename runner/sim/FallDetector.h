// When a closed-loop run has fallen, from ground truth: a fall ends the run as a result
// (ClosedLoopMetrics::fell, fall_reason), never as a crash.
#pragma once

#include <string>

#include <Eigen/Core>

#include "runner/config/SceneConfig.h"

namespace stairlab {

struct GroundTruth;

// The root link below this height above the surface under it is a fall [m] (HRP-4's pelvis
// stands at about 0.75 m at half-sitting; 0.45 m means the knees have folded).
constexpr double kFallBaseHeight_m = 0.45;
// The root link's z axis further than this from vertical is a fall [rad] (about 29°).
constexpr double kFallBaseTilt_rad = 0.5;

class FallDetector {
 public:
  explicit FallDetector(const SceneConfig& scene) : scene_(scene) {}

  // The reason the robot counts as fallen after this cycle, or "" when it stands, checked in this
  // order: "nan" (non-finite base position or joint targets), "base_low", "base_tilt",
  // "body_contact:<link>@(x,y,z)" (a non-foot link touching the world, at that point in W).
  std::string fallReason(const GroundTruth& truth, const Eigen::VectorXd& joint_targets_rad) const;

 private:
  const SceneConfig& scene_;
};

}  // namespace stairlab
