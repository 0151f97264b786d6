#include "runner/sim/PdServoMotor.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>

namespace stairlab {

PdServoMotor::PdServoMotor(btMultiBody* body, int link, const PdServoGains& gains, double dt_s)
    : btMultiBodyJointMotor(body, link, 0.0, gains.effort_limit_nm * dt_s), gains_(gains), dt_s_(dt_s) {
  setPositionTarget(0.0, 0.0);
  setVelocityTarget(0.0, 0.0);
}

// Bullet's motor row with zero gains fills the Jacobian and the joint's effective inverse inertia
// d = 1 / m_jacDiagABInv; the row is then made soft: Gauss-Seidel converges to
// q̇⁺ + compliance λ = v_target, i.e. λ = (v_target − q̇⁺) / compliance.
void PdServoMotor::createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                                        const btContactSolverInfo& info) {
  const int before = rows.size();
  btMultiBodyJointMotor::createConstraintRows(rows, data, info);
  if (rows.size() != before + 1) return;
  btMultiBodySolverConstraint& row = rows[before];
  const double q = m_bodyA->getJointPos(m_linkA);
  const double v = m_bodyA->getJointVel(m_linkA);
  const ImplicitPdRow pd = implicitPdRow(gains_, q, target_rad_, dt_s_);
  const double inverse_inertia = 1.0 / row.m_jacDiagABInv;
  const double jac_diag_inv = 1.0 / (inverse_inertia + pd.compliance_rad_per_nms2);
  row.m_jacDiagABInv = jac_diag_inv;
  row.m_rhs = (pd.target_velocity_rad_s - v) * jac_diag_inv;
  row.m_rhsPenetration = 0.0;
  row.m_cfm = pd.compliance_rad_per_nms2 * jac_diag_inv;
}

}  // namespace stairlab
