// One row of Bullet's multibody solver on a single multibody (side A only, no side B), as the
// plant's own constraints build theirs (PdServoMotor, AnkleBushRows): its slots in the solver's
// Jacobian, velocity-change and unit-response buffers, the Jacobian copied in. The caller fills
// the response M⁻¹ Jᵀ and the row's law.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

namespace stairlab {

// Appends the row of `owner`'s dof `dof_index` on its body A (links `link_a`, `link_b` recorded
// for the solver's feedback) to `rows` and `data`: the body's delta-velocity slot (allocated on
// its first row), `jacobian` (6 + dofs values) copied to data.m_jacobians and room for the unit
// response at &data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex]. The reference holds until the
// next row is appended.
btMultiBodySolverConstraint& appendMultiBodySolverRow(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                                                      btMultiBodyConstraint& owner, btMultiBody& body, int link_a, int link_b,
                                                      int dof_index, const btScalar* jacobian);

}  // namespace stairlab
