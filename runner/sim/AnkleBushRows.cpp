#include "runner/sim/AnkleBushRows.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "runner/config/ServoModel.h"
#include "runner/sim/MultiBodySolverRow.h"

namespace stairlab {

AnkleBushRows::AnkleBushRows(btMultiBody* body, int foot_link, const Eigen::Matrix3d& R_sole_dof,
                             const Eigen::Vector3d& stiffness_nm_rad, const Eigen::Vector3d& damping_nms_rad, double dt_s)
    : btMultiBodyConstraint(body, nullptr, foot_link, -1, 3, false, MULTIBODY_CONSTRAINT_SPHERICAL_MOTOR),
      R_sole_dof_(R_sole_dof),
      stiffness_(stiffness_nm_rad),
      damping_(damping_nms_rad),
      dt_s_(dt_s) {
  m_maxAppliedImpulse = SIMD_INFINITY;
}

// Row k's Jacobian picks the sole axis k of the spherical joint's three velocities (the foot's
// angular velocity relative to the ankle, in the foot's principal axes): e_kᵀ R_sole_dof.
void AnkleBushRows::finalizeMultiDof() {
  allocateJacobiansMultiDof();
  const int offset = 6 + m_bodyA->getLink(m_linkA).m_dofOffset;
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) jacobianA(k)[offset + i] = R_sole_dof_(k, i);
  m_numDofsFinalized = m_jacSizeBoth;
}

// The foot's island (its sole collider); the rows touch no other body.
int AnkleBushRows::getIslandIdA() const {
  const btMultiBodyLinkCollider* collider = m_bodyA->getLink(m_linkA).m_collider;
  return collider != nullptr ? collider->getIslandTag() : -1;
}
int AnkleBushRows::getIslandIdB() const { return getIslandIdA(); }

// As PdServoMotor's row: the Jacobian, its articulated-body response M⁻¹ Jᵀ and the effective
// inverse inertia d = J M⁻¹ Jᵀ, then soft: Gauss-Seidel converges to J v⁺ = v_target − c λ.
// Warm start: λ = λ₀ + μ, λ₀ the last step's impulse applied to the body before the iterations
// (as Bullet's own warm start does: to the body's deferred velocity change and to the solver's),
// μ the row's unknown, whose equation J v⁺ = v_target − c (λ₀ + μ) moves c λ₀ into the
// right-hand side. (Bullet's SOLVER_USE_ARTICULATED_WARMSTARTING would warm-start every servo and
// contact too, and change the rest of the plant.)
void AnkleBushRows::createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                                         const btContactSolverInfo& /*info*/) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  if (m_numDofsFinalized != m_jacSizeBoth) return;
  const int ndof = m_bodyA->getNumDofs() + 6;
  const btScalar* v = m_bodyA->getJointVelMultiDof(m_linkA);
  const Eigen::Vector3d rate = R_sole_dof_ * Eigen::Vector3d(v[0], v[1], v[2]);
  warm_start_ = impulse();
  for (int k = 0; k < 3; ++k) {
    btMultiBodySolverConstraint& row = appendMultiBodySolverRow(rows, data, *this, *m_bodyA, m_linkA, -1, k, jacobianA(k));
    btScalar* response = &data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex];
    m_bodyA->calcAccelerationDeltasMultiDof(&data.m_jacobians[row.m_jacAindex], response, data.scratch_r, data.scratch_v);
    btScalar inverse_inertia = 0.0;
    for (int i = 0; i < ndof; ++i) inverse_inertia += data.m_jacobians[row.m_jacAindex + i] * response[i];
    // Joint-feedback bookkeeping only (the solver adds these as link constraint forces for
    // reporting): no Cartesian direction.
    row.m_contactNormal1.setZero();
    row.m_contactNormal2.setZero();
    row.m_relpos1CrossNormal.setZero();
    row.m_relpos2CrossNormal.setZero();
    row.m_friction = 0.0;
    row.m_appliedImpulse = 0.0;
    row.m_appliedPushImpulse = 0.0;
    row.m_lowerLimit = -SIMD_INFINITY;
    row.m_upperLimit = SIMD_INFINITY;
    const ImplicitPdRow law = implicitPdRow(PdServoGains{stiffness_[k], damping_[k], 0.0}, deflection_rad_[k], 0.0, dt_s_);
    const double jac_diag_inv = 1.0 / (inverse_inertia + law.compliance_rad_per_nms2);
    row.m_jacDiagABInv = jac_diag_inv;
    row.m_cfm = law.compliance_rad_per_nms2 * jac_diag_inv;
    row.m_rhs = (law.target_velocity_rad_s - rate[k]) * jac_diag_inv - warm_start_[k] * row.m_cfm;
    row.m_rhsPenetration = 0.0;
    m_data[k] = 0.0;  // μ, until the solver writes it back
    if (warm_start_[k] != 0.0) {
      m_bodyA->applyDeltaVeeMultiDof2(response, warm_start_[k]);
      for (int i = 0; i < ndof; ++i) data.m_deltaVelocities[row.m_deltaVelAindex + i] += response[i] * warm_start_[k];
    }
  }
}

Eigen::Vector3d AnkleBushRows::impulse() const {
  if (m_data.size() < 3) return warm_start_;  // before the first solve
  return warm_start_ + Eigen::Vector3d(m_data[0], m_data[1], m_data[2]);
}

void AnkleBushRows::reset() {
  warm_start_.setZero();
  for (int k = 0; k < 3 && k < m_data.size(); ++k) m_data[k] = 0.0;
}

}  // namespace stairlab
