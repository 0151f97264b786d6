#include "runner/sim/PdServoMotor.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include "runner/sim/JointSpaceInertia.h"
#include "runner/sim/MultiBodySolverRow.h"

namespace stairlab {

PdServoMotor::PdServoMotor(btMultiBody* body, int link, const PdServoGains& gains, double dt_s,
                           JointSpaceInertia* inertia)
    : btMultiBodyJointMotor(body, link, 0.0, gains.effort_limit_nm * dt_s), gains_(gains), dt_s_(dt_s), inertia_(inertia) {
  setPositionTarget(0.0, 0.0);
  setVelocityTarget(0.0, 0.0);
}

// The row Bullet's motor builds (btMultiBodyConstraint::fillMultiBodyConstraint), on the child's
// side only: Bullet's motor also gives the row a side B on the same multibody whose Jacobian is
// zero, and pays for its response M⁻¹ 0 (a whole articulated-body pass) and for a zero dot product
// and update in every iteration. Leaving it out adds or subtracts only exact zeros less, so the
// row's numbers and the solver's are bit-identical. The Jacobian is the unit vector of the joint's
// dof, d = J M⁻¹ Jᵀ its effective inverse inertia; the row is then made soft: Gauss-Seidel
// converges to q̇⁺ + compliance λ = v_target, i.e. λ = (v_target − q̇⁺) / compliance.
void PdServoMotor::createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                                        const btContactSolverInfo& /*info*/) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  if (m_numDofsFinalized != m_jacSizeBoth || m_maxAppliedImpulse == 0.0) return;
  btMultiBodySolverConstraint& row = appendMultiBodySolverRow(rows, data, *this, *m_bodyA, m_linkA, m_linkB, 0, jacobianA(0));
  const int ndof = m_bodyA->getNumDofs() + 6;
  btScalar* response = &data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex];
  if (inertia_ != nullptr) {
    if (!inertia_->current()) inertia_->update(*m_bodyA);
    inertia_->unitResponse(6 + m_bodyA->getLink(m_linkA).m_dofOffset, response);
  } else {
    m_bodyA->calcAccelerationDeltasMultiDof(&data.m_jacobians[row.m_jacAindex], response, data.scratch_r, data.scratch_v);
  }
  btScalar denominator = 0.0;
  for (int i = 0; i < ndof; ++i) denominator += data.m_jacobians[row.m_jacAindex + i] * response[i];
  const btScalar bullet_jac_diag_inv = denominator > SIMD_EPSILON ? 1.0 / denominator : 0.0;

  const btVector3 axis_W = quatRotate(m_bodyA->getLink(m_linkA).m_cachedWorldTransform.getRotation(),
                                      m_bodyA->getLink(m_linkA).m_axes[0].m_topVec);
  row.m_contactNormal1.setZero();
  row.m_contactNormal2.setZero();
  row.m_relpos1CrossNormal = axis_W;
  row.m_relpos2CrossNormal = -axis_W;
  row.m_friction = 0.0;
  row.m_appliedImpulse = 0.0;
  row.m_appliedPushImpulse = 0.0;
  row.m_lowerLimit = -m_maxAppliedImpulse;
  row.m_upperLimit = m_maxAppliedImpulse;

  const double q = m_bodyA->getJointPos(m_linkA);
  const double v = m_bodyA->getJointVel(m_linkA);
  const ImplicitPdRow pd = implicitPdRow(gains_, q, target_rad_, dt_s_);
  const double inverse_inertia = 1.0 / bullet_jac_diag_inv;
  const double jac_diag_inv = 1.0 / (inverse_inertia + pd.compliance_rad_per_nms2);
  row.m_jacDiagABInv = jac_diag_inv;
  row.m_rhs = (pd.target_velocity_rad_s - v) * jac_diag_inv;
  row.m_rhsPenetration = 0.0;
  row.m_cfm = pd.compliance_rad_per_nms2 * jac_diag_inv;
}

}  // namespace stairlab
