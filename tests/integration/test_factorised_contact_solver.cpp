// FactorisedContactSolver (runner/sim/FactorisedContactSolver.h): a floating multibody whose
// box foot lands and rocks on a static box, soft contacts with friction anchors and two friction
// directions as BulletWorld sets them, PD servo rows, moves as under Bullet's own solver: bit for
// bit with Bullet's responses (our contact rows and our iteration over unit servo rows), to
// round-off with the contact responses from JointSpaceInertia.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include "runner/sim/FactorisedContactSolver.h"
#include "runner/sim/JointSpaceInertia.h"
#include "runner/sim/PdServoMotor.h"

namespace stairlab {
namespace {

// Base, two revolute links (hip pitch, knee), a spherical "bush" and a foot with a box collider.
struct FootOnGround {
  // `factorised`: our solver; `bullet_responses`: with Bullet's per-row response pass.
  explicit FootOnGround(bool factorised, bool bullet_responses = false) {
    if (factorised) solver = std::make_unique<FactorisedContactSolver>();
    else solver = std::make_unique<btMultiBodyConstraintSolver>();
    world = std::make_unique<btMultiBodyDynamicsWorld>(&dispatcher, &broadphase, solver.get(), &config);
    btContactSolverInfo& info = world->getSolverInfo();
    info.m_numIterations = 10;
    info.m_solverMode = SOLVER_USE_WARMSTARTING | SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_SIMD;
    info.m_timeStep = 1e-3;
    world->setGravity(btVector3(0, 0, -9.81));

    ground_shape = std::make_unique<btBoxShape>(btVector3(1, 1, 0.1));
    ground_shape->setMargin(0.001);
    ground.setCollisionShape(ground_shape.get());
    btTransform T;
    T.setIdentity();
    T.setOrigin(btVector3(0, 0, -0.1));
    ground.setWorldTransform(T);
    world->addCollisionObject(&ground, btBroadphaseProxy::StaticFilter,
                              btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);

    body = std::make_unique<btMultiBody>(4, 5.0, btVector3(0.05, 0.05, 0.05), false, false);
    const btQuaternion none(0, 0, 0, 1);
    body->setupRevolute(0, 2.0, btVector3(0.02, 0.02, 0.005), -1, none, btVector3(0, 1, 0), btVector3(0, 0, -0.1),
                        btVector3(0, 0, -0.15), true);
    body->setupRevolute(1, 1.5, btVector3(0.015, 0.015, 0.004), 0, none, btVector3(0, 1, 0), btVector3(0, 0, -0.15),
                        btVector3(0, 0, -0.15), true);
    body->setupSpherical(2, 0.3, btVector3(0.001, 0.001, 0.001), 1, none, btVector3(0, 0, -0.15), btVector3(0, 0, -0.02), true);
    body->setupRevolute(3, 0.8, btVector3(0.002, 0.004, 0.005), 2, none, btVector3(1, 0, 0), btVector3(0, 0, -0.02),
                        btVector3(0.02, 0, -0.03), true);
    body->finalizeMultiDof();
    body->setLinearDamping(0.0);
    body->setAngularDamping(0.0);
    body->setCanSleep(false);
    // Foot flat, 2 mm above the ground, the base moving sideways: it lands, slides, then sticks.
    btTransform base;
    base.setIdentity();
    base.setOrigin(btVector3(0, 0, 0.78 + 0.002));  // the foot's bottom 0.78 m below the base's CoM
    body->setBaseWorldTransform(base);
    body->setJointPos(0, 0.1);
    body->setJointPos(1, -0.1);
    body->setBaseVel(btVector3(0.05, 0.02, 0));
    world->addMultiBody(body.get());

    foot_shape = std::make_unique<btBoxShape>(btVector3(0.11, 0.065, 0.01));
    foot_shape->setMargin(0.001);
    for (int b = 0; b < 5; ++b) {
      auto collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), b - 1);
      const bool foot = b == 4;
      collider->setCollisionShape(foot ? static_cast<btCollisionShape*>(foot_shape.get()) : &empty);
      collider->setFriction(0.7);
      if (foot) {
        collider->setContactStiffnessAndDamping(3e5, 3e3);
        collider->setCollisionFlags(collider->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
      }
      world->addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter, foot ? int(btBroadphaseProxy::StaticFilter) : 0);
      if (b == 0) body->setBaseCollider(collider.get());
      else body->getLink(b - 1).m_collider = collider.get();
      colliders.push_back(std::move(collider));
    }
    if (factorised) {
      inertia = std::make_unique<JointSpaceInertia>(*body);
      auto* ours = static_cast<FactorisedContactSolver*>(solver.get());
      ours->useInertia(body.get(), inertia.get());
      ours->useBulletResponses(bullet_responses);
    }
    // Torque-level PD servos (unit-Jacobian rows, Bullet's response pass) hold the legs' posture;
    // the bush stays passive.
    for (int link : {0, 1, 3}) {
      auto motor = std::make_unique<PdServoMotor>(body.get(), link, PdServoGains{200.0, 5.0, 50.0}, 1e-3);
      motor->setTarget(body->getJointPos(link));
      world->addMultiBodyConstraint(motor.get());
      motors.push_back(std::move(motor));
    }
  }
  ~FootOnGround() {
    for (auto& m : motors) world->removeMultiBodyConstraint(m.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    world->removeCollisionObject(&ground);
    world->removeMultiBody(body.get());
  }

  void step() {
    if (inertia) inertia->invalidate();
    world->stepSimulation(1e-3, 0, 1e-3);
  }
  int contactPoints() const {
    int n = 0;
    for (int m = 0; m < dispatcher.getNumManifolds(); ++m) n += dispatcher.getManifoldByIndexInternal(m)->getNumContacts();
    return n;
  }
  std::vector<double> state() const {
    std::vector<double> s;
    const btVector3 p = body->getBasePos();
    s.insert(s.end(), {p.x(), p.y(), p.z()});
    const btScalar* v = body->getVelocityVector();
    s.insert(s.end(), v, v + 6 + body->getNumDofs());
    return s;
  }

  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btBoxShape> ground_shape, foot_shape;
  btEmptyShape empty;
  btCollisionObject ground;
  std::unique_ptr<btMultiBody> body;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<PdServoMotor>> motors;
  std::unique_ptr<JointSpaceInertia> inertia;
};

double maxDifference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}

// Our row set-up with Bullet's response pass, and our iteration, are Bullet's solver, bit for bit,
// through landing, sliding, rocking onto an edge and back (400 steps, contacts from 1 to 4 points).
TEST(FactorisedContactSolver, RowsAreBulletsBitForBit) {
  FootOnGround bullet(false), ours(true, true);
  int steps_in_contact = 0;
  for (int k = 0; k < 400; ++k) {
    bullet.step();
    ours.step();
    ASSERT_EQ(ours.contactPoints(), bullet.contactPoints()) << "step " << k;
    steps_in_contact += bullet.contactPoints() > 0;
    ASSERT_EQ(maxDifference(bullet.state(), ours.state()), 0.0) << "step " << k;
  }
  EXPECT_GT(steps_in_contact, 250);
}

// With the factor's responses, a step with four contact points moves the body as Bullet's does
// to round-off (later steps part where the narrowphase is discontinuous: an edge landing).
TEST(FactorisedContactSolver, FactorisedStepEqualsBulletsToRoundOff) {
  FootOnGround bullet(false), ours(true);
  bullet.step();
  ours.step();
  ASSERT_EQ(bullet.contactPoints(), 4);
  ASSERT_EQ(ours.contactPoints(), 4);
  const std::vector<double> a = bullet.state(), b = ours.state();
  double largest = 0.0;
  for (double x : a) largest = std::max(largest, std::abs(x));
  EXPECT_GT(largest, 0.1);
  EXPECT_LT(maxDifference(a, b), 1e-12 * largest + 1e-14);
}

// The rows hold the foot on the ground (it would fall 0.8 m in 0.4 s without them): the
// comparison above is not passed by a world whose contacts do nothing.
TEST(FactorisedContactSolver, ContactsHoldTheFoot) {
  FootOnGround ours(true);
  for (int k = 0; k < 400; ++k) ours.step();
  EXPECT_GT(ours.body->getLink(3).m_cachedWorldTransform.getOrigin().z(), 0.0);
}

}  // namespace
}  // namespace stairlab
