// Bullet side of the torque-level PD servo (runner/config/ServoModel.h): a joint motor whose row is
// the implicit PD's soft velocity constraint (ImplicitPdRow) instead of Bullet's hard velocity
// target, so that the servo has a finite stiffness K and damping D while the solver handles it
// with the contacts in the same step, stable at any physics rate. Impulse bounded by effort × dt.
// Given a JointSpaceInertia, the row's response M⁻¹ e_k is read from its once-per-step factor
// instead of Bullet's articulated-body pass per row (equal to round-off, issue 21).
#pragma once

#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>

#include "runner/config/ServoModel.h"

namespace stairlab {

class JointSpaceInertia;

class PdServoMotor : public btMultiBodyJointMotor {
 public:
  // `inertia` (may be null: Bullet's own response pass) is shared by the body's servos, updated by
  // the first of them to build its row after the world invalidated it.
  PdServoMotor(btMultiBody* body, int link, const PdServoGains& gains, double dt_s, JointSpaceInertia* inertia = nullptr);
  void setTarget(double target_rad) { target_rad_ = target_rad; }
  double target() const { return target_rad_; }
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;

 private:
  PdServoGains gains_;
  double dt_s_;
  double target_rad_ = 0.0;
  JointSpaceInertia* inertia_ = nullptr;
};

}  // namespace stairlab
