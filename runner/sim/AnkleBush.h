// Bullet side of the ankle flexibility (runner/config/AnkleFlexibility.h): the spring-damper torque
// τ = −K θ − D θ̇ per sole axis (roll, pitch, yaw) on the spherical joint between an ankle link and
// its foot, added as a joint torque before every physics step, so that Bullet's articulated-body
// step integrates it exactly and the static law holds to round-off.
// Constraint rows were tried first (implicit, stable at any step) and rejected: Gauss-Seidel on
// the light foot, pinned between the bush, the ankle motors and the stiff sole contacts, left a
// third of the static torque or a phantom damper torque after 10 iterations. Explicit torques are
// stable when the free foot's mode is resolved: ω dt < 2 with ω = √(K / I_foot) and D dt / I_foot < 2
// (I_foot ≈ 0.006 kg m² about the ankle: K = 3000 N m/rad needs a physics rate ≥ 400 Hz).
#pragma once

#include <Eigen/Dense>

#include "runner/config/AnkleFlexibility.h"

class btMultiBody;

namespace stairlab {

class AnkleBush {
 public:
  // `foot_link`: Bullet index of the foot link on a spherical joint. `R_sole_dof`: rotation from
  // the joint's velocity coordinates (the foot's principal-axes frame) to the sole axes.
  AnkleBush(btMultiBody* body, int foot_link, const Eigen::Matrix3d& R_sole_dof, const AnkleFlexibilityConfig& config);

  // Deflection of the foot from its rest pose relative to the ankle, as a rotation vector in the
  // sole axes [rad], from the link poses; and its rate from the joint velocities [rad/s].
  void setDeflection(const Eigen::Vector3d& deflection_rad) { deflection_rad_ = deflection_rad; }
  const Eigen::Vector3d& deflection() const { return deflection_rad_; }
  Eigen::Vector3d deflectionRate() const;
  // −K θ − D θ̇ [N m], sole axes: the torque of the ankle on the foot through the bush.
  Eigen::Vector3d torque() const;
  // Adds torque() to the joint; call before every physics step (Bullet clears joint torques).
  void apply();

 private:
  btMultiBody* body_;
  int link_;
  Eigen::Matrix3d R_sole_dof_;
  Eigen::Vector3d stiffness_, damping_;
  Eigen::Vector3d deflection_rad_ = Eigen::Vector3d::Zero();
};

}  // namespace stairlab
