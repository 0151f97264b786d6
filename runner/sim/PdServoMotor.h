// Bullet side of the torque-level PD servo (runner/config/ServoModel.h): a joint motor whose row is
// the implicit PD's soft velocity constraint (ImplicitPdRow) instead of Bullet's hard velocity
// target, so that the servo has a finite stiffness K and damping D while the solver handles it
// with the contacts in the same step, stable at any physics rate. Impulse bounded by effort × dt.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>

#include "runner/config/ServoModel.h"

namespace stairlab {

class PdServoMotor : public btMultiBodyJointMotor {
 public:
  PdServoMotor(btMultiBody* body, int link, const PdServoGains& gains, double dt_s);
  void setTarget(double target_rad) { target_rad_ = target_rad; }
  double target() const { return target_rad_; }
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;

 private:
  PdServoGains gains_;
  double dt_s_;
  double target_rad_ = 0.0;
};

}  // namespace stairlab
