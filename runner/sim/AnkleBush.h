// Bullet side of the ankle flexibility (runner/config/AnkleFlexibility.h): the spring-damper
// τ = −K θ − D θ̇ per sole axis (roll, pitch, yaw) on the spherical joint between an ankle link and
// its foot. `explicit` (Bullet's default, `auto`): a joint torque at the start-of-step state
// added before every step, exact at rest, but stable only if the free foot's mode is resolved,
// ω dt < 2 with ω = √(K / I_foot) and D dt / I_foot < 2 (I_foot ≈ 0.006 kg m² about the ankle;
// on the closed loop K = 2000 N m/rad falls below 1 kHz). `implicit` (experimental): the
// backward-Euler law as three warm-started soft rows (AnkleBushRows.h) solved with the servos
// and contacts, stable at any step; its static law depends on Gauss-Seidel's convergence (within
// 3 % at 1 kHz and the default stiffness, far worse at 200 Hz or 10× stiffer: runner/sim/README.md).
// Tried and rejected: rows without warm start (a third of the static torque after 10
// iterations) and an explicit spring with implicit damper rows (diverged at 200 Hz, K = 20 000).
#pragma once

#include <memory>

#include <Eigen/Dense>

#include "runner/config/AnkleFlexibility.h"

class btMultiBody;
class btMultiBodyConstraint;

namespace stairlab {

class AnkleBushRows;

class AnkleBush {
 public:
  // `foot_link`: Bullet index of the foot link on a spherical joint. `R_sole_dof`: rotation from
  // the joint's velocity coordinates (the foot's principal-axes frame) to the sole axes.
  AnkleBush(btMultiBody* body, int foot_link, const Eigen::Matrix3d& R_sole_dof, const AnkleFlexibilityConfig& config,
            double dt_s);
  AnkleBush(AnkleBush&&) noexcept;
  ~AnkleBush();

  // Deflection of the foot from its rest pose relative to the ankle, as a rotation vector in the
  // sole axes [rad], from the link poses; and its rate from the joint velocities [rad/s].
  void setDeflection(const Eigen::Vector3d& deflection_rad) { deflection_rad_ = deflection_rad; }
  const Eigen::Vector3d& deflection() const { return deflection_rad_; }
  Eigen::Vector3d deflectionRate() const;
  // The torque of the ankle on the foot through the bush during the last step [N m], sole axes:
  // what apply() added (explicit) or the rows' impulses / dt (implicit); zero before the first step.
  Eigen::Vector3d torque() const;
  // Explicit: adds the torque to the joint; implicit: hands θ to the rows. Call before every
  // physics step (Bullet clears joint torques).
  void apply();
  // Forgets the last step (a world reset): what torque() reports.
  void reset();
  // The implicit damper rows, for the world to solve (nullptr with the explicit law).
  btMultiBodyConstraint* rows();

 private:
  btMultiBody* body_;
  int link_;
  Eigen::Matrix3d R_sole_dof_;
  Eigen::Vector3d stiffness_, damping_;
  double dt_s_;
  std::unique_ptr<AnkleBushRows> rows_;
  Eigen::Vector3d deflection_rad_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d applied_torque_ = Eigen::Vector3d::Zero();  // sole axes, by the last apply()
};

}  // namespace stairlab
