#include "runner/sim/MultiBodySolverRow.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>

namespace stairlab {

btMultiBodySolverConstraint& appendMultiBodySolverRow(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                                                      btMultiBodyConstraint& owner, btMultiBody& body, int link_a, int link_b,
                                                      int dof_index, const btScalar* jacobian) {
  btMultiBodySolverConstraint& row = rows.expandNonInitializing();
  row.m_multiBodyA = &body;
  row.m_multiBodyB = nullptr;
  row.m_solverBodyIdA = -1;
  row.m_solverBodyIdB = -1;
  row.m_linkA = link_a;
  row.m_linkB = link_b;
  row.m_orgConstraint = &owner;
  row.m_orgDofIndex = dof_index;
  const int ndof = body.getNumDofs() + 6;
  row.m_deltaVelAindex = body.getCompanionId();
  if (row.m_deltaVelAindex < 0) {
    row.m_deltaVelAindex = data.m_deltaVelocities.size();
    body.setCompanionId(row.m_deltaVelAindex);
    data.m_deltaVelocities.resize(data.m_deltaVelocities.size() + ndof);
  }
  row.m_jacAindex = data.m_jacobians.size();
  row.m_deltaVelBindex = row.m_deltaVelAindex;
  row.m_jacBindex = row.m_jacAindex;
  data.m_jacobians.resize(data.m_jacobians.size() + ndof);
  for (int i = 0; i < ndof; ++i) data.m_jacobians[row.m_jacAindex + i] = jacobian[i];
  data.m_deltaVelocitiesUnitImpulse.resize(data.m_deltaVelocitiesUnitImpulse.size() + ndof);
  return row;
}

}  // namespace stairlab
