// How far each shank of the simulated robot passes from the staircase, from its collision shapes
// (the spheres and cylinders of the knee link, URDF) and the scene's StairGeometry: the clearance
// metrics of issue 22 (the stance shank meets the next nosing above the paper's rise).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "stabilizer/FootstepPlan.h"
#include "stabilizer/RobotModel.h"

namespace stairlab {

class SimWorld;

class ShankClearance {
 public:
  // Clearance of each leg [m] (stabilizer/StairClearance.h: -radius in contact) and the tread
  // whose block is nearest.
  struct Reading {
    double left_m = 0.0, right_m = 0.0;
    int left_tread = 0, right_tread = 0;
  };

  // The shapes of the bodies of frames L_KNEE_P_LINK and R_KNEE_P_LINK of `sim_model`; a
  // cylinder is taken as the capsule over its axis (its end spheres are shapes of their own in
  // HRP-4's URDF). Both arguments must outlive this.
  ShankClearance(const RobotModel& sim_model, const StairGeometry& stairs);

  // The world as it is now. Allocation-free.
  Reading measure(const SimWorld& world) const;

 private:
  struct Capsule {
    int body = -1;
    Eigen::Vector3d a_B = Eigen::Vector3d::Zero(), b_B = Eigen::Vector3d::Zero();
    double radius_m = 0.0;
    bool left = false;
  };
  const StairGeometry& stairs_;
  std::vector<Capsule> capsules_;
};

}  // namespace stairlab
