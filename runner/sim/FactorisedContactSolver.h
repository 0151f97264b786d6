// Bullet's multibody constraint solver with the robot's contact rows' Jacobians J and responses
// M⁻¹ Jᵀ read from the once-per-step JointSpaceInertia instead of Bullet's per-row chain walk and
// one articulated-body pass per row (calcAccelerationDeltasMultiDof, the largest cost of the
// realistic Bullet step after the servo rows had moved to the factor; issue 21). Rows are otherwise built as Bullet 3.24 builds them
// for a multibody touching a static object; any other contact (two multibodies, a rigid body,
// rolling or spinning friction, friction-direction caching, articulated warm starting) is left
// to Bullet. Equal to Bullet's rows to round-off, not bit for bit. Its iterations are Bullet's, in
// Bullet's order, but a row whose Jacobian is one unit entry (a servo's) reads its velocity change
// from that entry instead of a dot product over every coordinate (the same number: the other
// products are exact zeros).
#pragma once

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <LinearMath/btAlignedObjectArray.h>

class btMultiBody;

namespace stairlab {

class JointSpaceInertia;

class FactorisedContactSolver : public btMultiBodyConstraintSolver {
 public:
  // Contacts of `body` take their responses from `inertia` (shared with the servos, refreshed by
  // whichever row needs it first in a step); null: Bullet's own path for every contact.
  void useInertia(const btMultiBody* body, JointSpaceInertia* inertia) {
    body_ = body;
    inertia_ = inertia;
  }
  // For tests: the rows built here with Bullet's own per-row Jacobian and response pass, which then must give
  // Bullet's solver's numbers bit for bit (the row set-up is ours either way).
  void useBulletResponses(bool bullet_responses) { bullet_responses_ = bullet_responses; }

 protected:
  void convertContacts(btPersistentManifold** manifolds, int num_manifolds, const btContactSolverInfo& info) override;
  btScalar solveSingleIteration(int iteration, btCollisionObject** bodies, int num_bodies, btPersistentManifold** manifolds,
                                int num_manifolds, btTypedConstraint** constraints, int num_constraints,
                                const btContactSolverInfo& info, btIDebugDraw* debug_drawer) override;

 private:
  // The robot is side A (`robot_is_a`) or side B of `manifold`, the other side a static object.
  void convertStaticContact(btPersistentManifold* manifold, bool robot_is_a, const btContactSolverInfo& info);
  void setupRow(btMultiBodySolverConstraint& row, const btVector3& normal, btManifoldPoint& cp, bool robot_is_a,
                const btVector3& static_origin, const btContactSolverInfo& info, bool is_friction);
  bool handles(const btPersistentManifold& manifold, bool& robot_is_a) const;
  // Per non-contact row: the coordinate of its single unit Jacobian entry, or -1 (any other row).
  void findUnitRows();
  btScalar resolveUnitRow(const btMultiBodySolverConstraint& row, int coordinate);

  const btMultiBody* body_ = nullptr;
  JointSpaceInertia* inertia_ = nullptr;
  bool bullet_responses_ = false;
  bool unit_rows_found_ = false;         // this step's rows went through findUnitRows
  btAlignedObjectArray<int> unit_rows_;  // per m_multiBodyNonContactConstraints entry
};

}  // namespace stairlab
