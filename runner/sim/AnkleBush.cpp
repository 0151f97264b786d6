#include "runner/sim/AnkleBush.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include "runner/sim/AnkleBushRows.h"

namespace stairlab {

AnkleBush::AnkleBush(btMultiBody* body, int foot_link, const Eigen::Matrix3d& R_sole_dof,
                     const AnkleFlexibilityConfig& config, double dt_s)
    : body_(body),
      link_(foot_link),
      R_sole_dof_(R_sole_dof),
      stiffness_(config.ankle_roll_stiffness_nm_rad, config.ankle_pitch_stiffness_nm_rad,
                 config.ankle_yaw_stiffness_nm_rad),
      damping_(config.ankle_roll_damping_nms_rad, config.ankle_pitch_damping_nms_rad, config.ankle_yaw_damping_nms_rad),
      dt_s_(dt_s) {
  if (resolvedAnkleIntegration(config.ankle_integration, false) == AnkleIntegration::kImplicit)
    rows_ = std::make_unique<AnkleBushRows>(body, foot_link, R_sole_dof, stiffness_, damping_, dt_s);
}

AnkleBush::AnkleBush(AnkleBush&&) noexcept = default;
AnkleBush::~AnkleBush() = default;

// A spherical joint's three velocities are the foot's angular velocity relative to its parent, in
// the foot's (principal-axes) frame.
Eigen::Vector3d AnkleBush::deflectionRate() const {
  const btScalar* v = body_->getJointVelMultiDof(link_);
  return R_sole_dof_ * Eigen::Vector3d(v[0], v[1], v[2]);
}

Eigen::Vector3d AnkleBush::torque() const {
  if (rows_ == nullptr) return applied_torque_;
  return applied_torque_ + rows_->impulse() / dt_s_;
}

void AnkleBush::apply() {
  if (rows_ != nullptr) {
    rows_->setDeflection(deflection_rad_);
    return;
  }
  applied_torque_ = -stiffness_.cwiseProduct(deflection_rad_) - damping_.cwiseProduct(deflectionRate());
  const Eigen::Vector3d torque_dof = R_sole_dof_.transpose() * applied_torque_;
  for (int i = 0; i < 3; ++i) body_->addJointTorqueMultiDof(link_, i, torque_dof[i]);
}

void AnkleBush::reset() {
  applied_torque_.setZero();
  if (rows_ != nullptr) rows_->reset();
}

btMultiBodyConstraint* AnkleBush::rows() { return rows_.get(); }

}  // namespace stairlab
