#include "runner/sim/FactorisedContactSolver.h"

#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "runner/sim/JointSpaceInertia.h"

namespace stairlab {

// Our rows for manifolds between the factorised body and a plain static object whose points carry
// no rolling or spinning friction; Bullet's for the rest.
bool FactorisedContactSolver::handles(const btPersistentManifold& manifold, bool& robot_is_a) const {
  const auto* a = btMultiBodyLinkCollider::upcast(manifold.getBody0());
  const auto* b = btMultiBodyLinkCollider::upcast(manifold.getBody1());
  if ((a == nullptr) == (b == nullptr)) return false;
  robot_is_a = a != nullptr;
  const btMultiBodyLinkCollider* robot = robot_is_a ? a : b;
  const btCollisionObject* other = robot_is_a ? manifold.getBody1() : manifold.getBody0();
  if (robot->m_multiBody != body_ || btRigidBody::upcast(other) != nullptr || !other->isStaticObject()) return false;
  for (int p = 0; p < manifold.getNumContacts(); ++p) {
    const btManifoldPoint& cp = manifold.getContactPoint(p);
    if (cp.m_combinedRollingFriction > 0 || cp.m_combinedSpinningFriction > 0) return false;
  }
  return true;
}

// The order of Bullet's convertContacts: the manifolds' rows, then the multibody constraints'.
// Which array a row lands in, not the order rows are built, fixes the iterations' order.
void FactorisedContactSolver::convertContacts(btPersistentManifold** manifolds, int num_manifolds,
                                              const btContactSolverInfo& info) {
  const bool bullet_only = inertia_ == nullptr ||
                           (info.m_solverMode & (SOLVER_ENABLE_FRICTION_DIRECTION_CACHING | SOLVER_USE_ARTICULATED_WARMSTARTING));
  unit_rows_found_ = false;
  if (bullet_only) {
    btMultiBodyConstraintSolver::convertContacts(manifolds, num_manifolds, info);
    return;
  }
  for (int i = 0; i < num_manifolds; ++i) {
    bool robot_is_a = false;
    if (handles(*manifolds[i], robot_is_a)) {
      convertStaticContact(manifolds[i], robot_is_a, info);
    } else if (btMultiBodyLinkCollider::upcast(manifolds[i]->getBody0()) == nullptr &&
               btMultiBodyLinkCollider::upcast(manifolds[i]->getBody1()) == nullptr) {
      convertContact(manifolds[i], info);
    } else {
      convertMultiBodyContact(manifolds[i], info);
    }
  }
  for (int i = 0; i < m_tmpNumMultiBodyConstraints; ++i) {
    m_data.m_solverBodyPool = &m_tmpSolverBodyPool;
    m_data.m_fixedBodyId = m_fixedBodyId;
    m_tmpMultiBodyConstraints[i]->createConstraintRows(m_multiBodyNonContactConstraints, m_data, info);
  }
  findUnitRows();
}

void FactorisedContactSolver::findUnitRows() {
  unit_rows_.resize(m_multiBodyNonContactConstraints.size());
  for (int r = 0; r < m_multiBodyNonContactConstraints.size(); ++r) {
    const btMultiBodySolverConstraint& row = m_multiBodyNonContactConstraints[r];
    unit_rows_[r] = -1;
    if (row.m_multiBodyA == nullptr || row.m_multiBodyB != nullptr || row.m_solverBodyIdB >= 0) continue;
    const btScalar* jacobian = &m_data.m_jacobians[row.m_jacAindex];
    int unit = -1;
    bool other_nonzero = false;
    for (int i = 0; i < row.m_multiBodyA->getNumDofs() + 6; ++i) {
      if (jacobian[i] == btScalar(1) && unit < 0) unit = i;
      else if (jacobian[i] != btScalar(0)) other_nonzero = true;
    }
    if (!other_nonzero) unit_rows_[r] = unit;
  }
  unit_rows_found_ = true;
}

// Bullet's row update (resolveSingleConstraintRowGeneric) for J = e_k on side A alone: J Δv is
// Δv_k, side B adds nothing; the clamp, the solver's velocity change and the body's velocities
// are updated as Bullet updates them.
btScalar FactorisedContactSolver::resolveUnitRow(const btMultiBodySolverConstraint& row, int coordinate) {
  btScalar impulse_change = row.m_rhs - btScalar(row.m_appliedImpulse) * row.m_cfm;
  impulse_change -= m_data.m_deltaVelocities[row.m_deltaVelAindex + coordinate] * row.m_jacDiagABInv;
  const btScalar total = btScalar(row.m_appliedImpulse) + impulse_change;
  if (total < row.m_lowerLimit) {
    impulse_change = row.m_lowerLimit - row.m_appliedImpulse;
    row.m_appliedImpulse = row.m_lowerLimit;
  } else if (total > row.m_upperLimit) {
    impulse_change = row.m_upperLimit - row.m_appliedImpulse;
    row.m_appliedImpulse = row.m_upperLimit;
  } else {
    row.m_appliedImpulse = total;
  }
  btScalar* response = &m_data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex];
  applyDeltaVee(response, impulse_change, row.m_deltaVelAindex, row.m_multiBodyA->getNumDofs() + 6);
#ifdef DIRECTLY_UPDATE_VELOCITY_DURING_SOLVER_ITERATIONS  // as Bullet's header sets it
  row.m_multiBodyA->applyDeltaVeeMultiDof2(response, impulse_change);
#endif
  return impulse_change / row.m_jacDiagABInv;
}

// Bullet 3.24's iteration for what this solver's set-up produces (one inner non-contact pass,
// two friction directions in an implicit cone, no spinning or torsional friction): non-contact
// rows forward on odd iterations and backward on even ones, normal rows, then each point's two
// friction rows bounded by the friction coefficient times its normal impulse. Anything else:
// Bullet's own iteration.
btScalar FactorisedContactSolver::solveSingleIteration(int iteration, btCollisionObject** bodies, int num_bodies,
                                                       btPersistentManifold** manifolds, int num_manifolds,
                                                       btTypedConstraint** constraints, int num_constraints,
                                                       const btContactSolverInfo& info, btIDebugDraw* debug_drawer) {
  const bool ours = unit_rows_found_ && unit_rows_.size() == m_multiBodyNonContactConstraints.size() &&
                    info.m_numNonContactInnerIterations == 1 && m_multiBodySpinningFrictionContactConstraints.size() == 0 &&
                    m_multiBodyTorsionalFrictionContactConstraints.size() == 0 &&
                    (info.m_solverMode & SOLVER_USE_2_FRICTION_DIRECTIONS) &&
                    !(info.m_solverMode & SOLVER_DISABLE_IMPLICIT_CONE_FRICTION);
  if (!ours)
    return btMultiBodyConstraintSolver::solveSingleIteration(iteration, bodies, num_bodies, manifolds, num_manifolds,
                                                             constraints, num_constraints, info, debug_drawer);
  btScalar residual = btSequentialImpulseConstraintSolver::solveSingleIteration(
      iteration, bodies, num_bodies, manifolds, num_manifolds, constraints, num_constraints, info, debug_drawer);
  auto touched = [](const btMultiBodySolverConstraint& row) {
    if (row.m_multiBodyA) row.m_multiBodyA->setPosUpdated(false);
    if (row.m_multiBodyB) row.m_multiBodyB->setPosUpdated(false);
  };

  btScalar non_contact = 0;
  const int num_rows = m_multiBodyNonContactConstraints.size();
  for (int j = 0; j < num_rows; ++j) {
    const int r = (iteration & 1) ? j : num_rows - 1 - j;
    btMultiBodySolverConstraint& row = m_multiBodyNonContactConstraints[r];
    const btScalar change = unit_rows_[r] >= 0 ? resolveUnitRow(row, unit_rows_[r]) : resolveSingleConstraintRowGeneric(row);
    non_contact = btMax(non_contact, change * change);
    touched(row);
  }
  residual = btMax(residual, non_contact);

  const bool within = iteration < info.m_numIterations;
  for (int j = 0; j < m_multiBodyNormalContactConstraints.size(); ++j) {
    btMultiBodySolverConstraint& row = m_multiBodyNormalContactConstraints[j];
    const btScalar change = within ? resolveSingleConstraintRowGeneric(row) : btScalar(0);
    residual = btMax(residual, change * change);
    touched(row);
  }
  if (!within) return residual;
  for (int j = 0; j + 1 < m_multiBodyFrictionContactConstraints.size(); j += 2) {
    btMultiBodySolverConstraint& first = m_multiBodyFrictionContactConstraints[j];
    btMultiBodySolverConstraint& second = m_multiBodyFrictionContactConstraints[j + 1];
    if (first.m_frictionIndex != second.m_frictionIndex) continue;
    const btScalar normal_impulse = m_multiBodyNormalContactConstraints[first.m_frictionIndex].m_appliedImpulse;
    first.m_lowerLimit = -(first.m_friction * normal_impulse);
    first.m_upperLimit = first.m_friction * normal_impulse;
    second.m_lowerLimit = -(second.m_friction * normal_impulse);
    second.m_upperLimit = second.m_friction * normal_impulse;
    const btScalar change = resolveConeFrictionConstraintRows(first, second);
    residual = btMax(residual, change * change);
    touched(second);
    touched(first);
  }
  return residual;
}

// Per point within the processing threshold: a normal row and two friction rows along the plane
// space of the normal (SOLVER_USE_2_FRICTION_DIRECTIONS), the friction rows pointing at their
// normal row and it at the first of them; a point beyond the threshold forgets its impulse.
void FactorisedContactSolver::convertStaticContact(btPersistentManifold* manifold, bool robot_is_a,
                                                   const btContactSolverInfo& info) {
  auto* object_a = const_cast<btCollisionObject*>(manifold->getBody0());
  auto* object_b = const_cast<btCollisionObject*>(manifold->getBody1());
  const auto* robot = btMultiBodyLinkCollider::upcast(robot_is_a ? object_a : object_b);
  const int static_id = getOrInitSolverBody(robot_is_a ? *object_b : *object_a, info.m_timeStep);
  const btVector3 static_origin = m_tmpSolverBodyPool[static_id].getWorldTransform().getOrigin();
  auto initialise = [&](btMultiBodySolverConstraint& row, btManifoldPoint& cp) {
    row.m_orgConstraint = nullptr;
    row.m_orgDofIndex = -1;
    row.m_solverBodyIdA = robot_is_a ? -1 : static_id;
    row.m_solverBodyIdB = robot_is_a ? static_id : -1;
    row.m_multiBodyA = robot_is_a ? robot->m_multiBody : nullptr;
    row.m_multiBodyB = robot_is_a ? nullptr : robot->m_multiBody;
    if (robot_is_a) row.m_linkA = robot->m_link;
    else row.m_linkB = robot->m_link;
    row.m_originalContactPoint = &cp;
  };
  for (int p = 0; p < manifold->getNumContacts(); ++p) {
    btManifoldPoint& cp = manifold->getContactPoint(p);
    if (cp.getDistance() > manifold->getContactProcessingThreshold()) {
      cp.m_appliedImpulse = 0;
      cp.m_prevRHS = 0;
      continue;
    }
    const int normal_index = m_multiBodyNormalContactConstraints.size();
    btMultiBodySolverConstraint& normal = m_multiBodyNormalContactConstraints.expandNonInitializing();
    initialise(normal, cp);
    setupRow(normal, cp.m_normalWorldOnB, cp, robot_is_a, static_origin, info, false);
    normal.m_frictionIndex = m_multiBodyFrictionContactConstraints.size();
    btPlaneSpace1(cp.m_normalWorldOnB, cp.m_lateralFrictionDir1, cp.m_lateralFrictionDir2);
    cp.m_lateralFrictionDir1.normalize();
    cp.m_lateralFrictionDir2.normalize();
    const int num_directions = (info.m_solverMode & SOLVER_USE_2_FRICTION_DIRECTIONS) ? 2 : 1;
    for (int d = 0; d < num_directions; ++d) {
      btVector3& direction = d == 0 ? cp.m_lateralFrictionDir1 : cp.m_lateralFrictionDir2;
      applyAnisotropicFriction(object_a, direction, btCollisionObject::CF_ANISOTROPIC_FRICTION);
      applyAnisotropicFriction(object_b, direction, btCollisionObject::CF_ANISOTROPIC_FRICTION);
      btMultiBodySolverConstraint& friction = m_multiBodyFrictionContactConstraints.expandNonInitializing();
      initialise(friction, cp);
      friction.m_frictionIndex = normal_index;
      setupRow(friction, direction, cp, robot_is_a, static_origin, info, true);
    }
    if (num_directions == 2 && (info.m_solverMode & SOLVER_DISABLE_VELOCITY_DEPENDENT_FRICTION_DIRECTION))
      cp.m_contactPointFlags |= BT_CONTACT_FLAG_LATERAL_FRICTION_INITIALIZED;
  }
}

// One row along `normal` (the contact normal on B, or a friction direction) with the robot's
// Jacobian at its own point, its response from the factor, soft (stiffness/damping) or rigid.
void FactorisedContactSolver::setupRow(btMultiBodySolverConstraint& row, const btVector3& normal, btManifoldPoint& cp,
                                       bool robot_is_a, const btVector3& static_origin, const btContactSolverInfo& info,
                                       bool is_friction) {
  btMultiBody* body = robot_is_a ? row.m_multiBodyA : row.m_multiBodyB;
  const int link = robot_is_a ? row.m_linkA : row.m_linkB;
  const double dt = info.m_timeStep;

  btScalar cfm = is_friction ? info.m_frictionCFM : info.m_globalCfm;
  btScalar erp = is_friction ? info.m_frictionERP : info.m_erp2;
  if (!is_friction) {
    if (cp.m_contactPointFlags & (BT_CONTACT_FLAG_HAS_CONTACT_CFM | BT_CONTACT_FLAG_HAS_CONTACT_ERP)) {
      if (cp.m_contactPointFlags & BT_CONTACT_FLAG_HAS_CONTACT_CFM) cfm = cp.m_contactCFM;
      if (cp.m_contactPointFlags & BT_CONTACT_FLAG_HAS_CONTACT_ERP) erp = cp.m_contactERP;
    } else if (cp.m_contactPointFlags & BT_CONTACT_FLAG_CONTACT_STIFFNESS_DAMPING) {
      btScalar denominator = dt * cp.m_combinedContactStiffness1 + cp.m_combinedContactDamping1;
      if (denominator < SIMD_EPSILON) denominator = SIMD_EPSILON;
      cfm = btScalar(1) / denominator;
      erp = dt * cp.m_combinedContactStiffness1 / denominator;
    }
  }
  cfm *= btScalar(1) / dt;

  // The robot's side: Jacobian and response, into the solver's arrays.
  const int ndof = body->getNumDofs() + 6;
  int velocity_index = body->getCompanionId();
  if (velocity_index < 0) {
    velocity_index = m_data.m_deltaVelocities.size();
    body->setCompanionId(velocity_index);
    m_data.m_deltaVelocities.resize(m_data.m_deltaVelocities.size() + ndof);
  }
  const int jacobian_index = m_data.m_jacobians.size();
  m_data.m_jacobians.resize(m_data.m_jacobians.size() + ndof);
  m_data.m_deltaVelocitiesUnitImpulse.resize(m_data.m_deltaVelocitiesUnitImpulse.size() + ndof);
  btScalar* jacobian = &m_data.m_jacobians[jacobian_index];
  btScalar* response = &m_data.m_deltaVelocitiesUnitImpulse[jacobian_index];
  const btVector3& point = robot_is_a ? cp.getPositionWorldOnA() : cp.getPositionWorldOnB();
  const btVector3 direction = robot_is_a ? normal : -normal;
  if (bullet_responses_) {
    body->fillContactJacobianMultiDof(link, point, direction, jacobian, m_data.scratch_r, m_data.scratch_v,
                                      m_data.scratch_m);
    body->calcAccelerationDeltasMultiDof(jacobian, response, m_data.scratch_r, m_data.scratch_v);
  } else {
    if (!inertia_->current()) inertia_->update(*body);
    const double point_W[3] = {point.x(), point.y(), point.z()};
    const double direction_W[3] = {direction.x(), direction.y(), direction.z()};
    inertia_->pointJacobian(link + 1, point_W, direction_W, jacobian);
    inertia_->responseFromRows(jacobian, response);
  }

  const btVector3 robot_origin = link < 0 ? body->getBasePos() : body->getLink(link).m_cachedWorldTransform.getOrigin();
  const btVector3 rel_pos_a = cp.getPositionWorldOnA() - (robot_is_a ? robot_origin : static_origin);
  const btVector3 rel_pos_b = cp.getPositionWorldOnB() - (robot_is_a ? static_origin : robot_origin);
  row.m_relpos1CrossNormal = rel_pos_a.cross(normal);
  row.m_contactNormal1 = normal;
  row.m_relpos2CrossNormal = -rel_pos_b.cross(normal);
  row.m_contactNormal2 = -normal;
  if (robot_is_a) {
    row.m_deltaVelAindex = velocity_index;
    row.m_jacAindex = jacobian_index;
    row.m_angularComponentB = btVector3(0, 0, 0);
  } else {
    row.m_deltaVelBindex = velocity_index;
    row.m_jacBindex = jacobian_index;
    row.m_angularComponentA = btVector3(0, 0, 0);
  }

  btScalar denominator = 0;
  for (int i = 0; i < ndof; ++i) denominator += jacobian[i] * response[i];
  const btScalar relaxation = info.m_sor;
  const btScalar d = denominator + cfm;
  row.m_jacDiagABInv = d > SIMD_EPSILON ? relaxation / d : btScalar(0);

  btScalar distance = 0;
  if (!is_friction) distance = cp.getDistance() + info.m_linearSlop;
  else if (cp.m_contactPointFlags & BT_CONTACT_FLAG_FRICTION_ANCHOR)
    distance = (cp.getPositionWorldOnA() - cp.getPositionWorldOnB()).dot(normal);

  btScalar rel_vel = 0;
  const btScalar* velocity = body->getVelocityVector();
  for (int i = 0; i < ndof; ++i) rel_vel += velocity[i] * jacobian[i];
  row.m_friction = cp.m_combinedFriction;
  btScalar restitution = 0;
  if (!is_friction) {
    restitution = restitutionCurve(rel_vel, cp.m_combinedRestitution, info.m_restitutionVelocityThreshold);
    if (restitution <= btScalar(0)) restitution = 0;
  }

  btScalar positional_error = 0;
  btScalar velocity_error = restitution - rel_vel;
  if (!is_friction && distance > 0) velocity_error -= distance / dt;
  else positional_error = -distance * erp / dt;
  row.m_rhs = positional_error * row.m_jacDiagABInv + velocity_error * row.m_jacDiagABInv;
  row.m_rhsPenetration = 0;
  row.m_lowerLimit = is_friction ? -row.m_friction : btScalar(0);
  row.m_upperLimit = is_friction ? row.m_friction : btScalar(1e10f);
  row.m_cfm = cfm * row.m_jacDiagABInv;
  row.m_appliedImpulse = 0;
  row.m_appliedPushImpulse = 0;
}

}  // namespace stairlab
