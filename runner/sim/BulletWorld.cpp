#include "runner/sim/BulletWorld.h"

#include "runner/sim/AnkleBush.h"
#include "runner/sim/ContactSums.h"
#include "runner/sim/FactorisedContactSolver.h"
#include "runner/sim/JointSpaceInertia.h"
#include "runner/sim/PdServoMotor.h"
#include "runner/sim/SceneGeometry.h"
#include "stabilizer/Pendulum.h"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

namespace stairlab {
namespace {

btVector3 toBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d toEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btQuaternion toBt(const Eigen::Quaterniond& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
Eigen::Quaterniond toEigen(const btQuaternion& q) { return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()); }
btTransform toBt(const Eigen::Isometry3d& X) {
  return btTransform(toBt(Eigen::Quaterniond(X.linear())), toBt(Eigen::Vector3d(X.translation())));
}
Eigen::Isometry3d toEigen(const btTransform& T) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = toEigen(T.getRotation()).normalized().toRotationMatrix();
  X.translation() = toEigen(T.getOrigin());
  return X;
}

// Principal axes of a body's inertia: Bullet's link frame is the CoM on principal axes.
struct PrincipalFrame {
  Eigen::Isometry3d X_body_com = Eigen::Isometry3d::Identity();
  Eigen::Vector3d inertia_diagonal = Eigen::Vector3d::Zero();
};

PrincipalFrame principalFrame(const RobotModel::Body& body) {
  PrincipalFrame f;
  f.X_body_com.translation() = body.com_B;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(body.inertia_com_B);
  Eigen::Matrix3d R = eig.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);  // right-handed
  f.X_body_com.linear() = R;
  f.inertia_diagonal = eig.eigenvalues().cwiseMax(1e-8);
  return f;
}

// The wrench an ankle sensor reads: the ground's wrench on the foot below it (`contact_W`, about the
// sole origin `sole_W`, in W) minus the foot's inertial force m a at its CoM (the static weight
// removed, as a calibrated sensor does; the foot's rotational inertia neglected), about the sensor
// origin, in the sensor frame.
Vector6d wrenchAcrossSensor(const Vector6d& contact_W, const Eigen::Vector3d& sole_W, const Eigen::Vector3d& com_W,
                            double mass, const Eigen::Vector3d& accel, const Eigen::Isometry3d& X_W_sensor) {
  const Eigen::Vector3d s = X_W_sensor.translation();
  const Eigen::Vector3d force_W = contact_W.tail<3>() - mass * accel;
  const Eigen::Vector3d torque_W = contact_W.head<3>() + (sole_W - s).cross(contact_W.tail<3>()) -
                                   (com_W - s).cross(mass * accel);
  Vector6d wrench;
  wrench.head<3>() = X_W_sensor.linear().transpose() * torque_W;
  wrench.tail<3>() = X_W_sensor.linear().transpose() * force_W;
  return wrench;
}

// Bullet's default pools (4096 manifolds and 4096 collision algorithms, zeroed at construction)
// cost more CPU than the first 10 s of a run's narrowphase. The scene needs far fewer: at most
// one algorithm per pair of a collider's child shape and a static box, and a manifold each
// (6 robot colliders with 14 child shapes, a handful of boxes). A pool that overflows falls back
// to the heap, which StepAllocatesNothing would see.
btDefaultCollisionConstructionInfo collisionPools() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 256;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 256;
  return info;
}

}  // namespace

struct BulletWorld::Impl {
  explicit Impl(const RobotModel& model)
      : configuration(model), kinematics(model), velocity(Eigen::VectorXd::Zero(model.numVelocities())),
        point_jacobian(3, model.numVelocities()) {}
  ~Impl() {
    for (auto& m : motors) world.removeMultiBodyConstraint(m.get());
    for (auto& b : bushes)
      if (b.rows() != nullptr) world.removeMultiBodyConstraint(b.rows());
    for (auto& l : limits) world.removeMultiBodyConstraint(l.get());
    for (auto& c : colliders) world.removeCollisionObject(c.get());
    for (auto& s : statics) world.removeCollisionObject(s.get());
    if (body) world.removeMultiBody(body.get());
  }

  // The constructor's steps, in the order that fixes the solver's (and so the runs') numbers.
  void configureSolver(const SceneConfig& scene, double dt);
  void addStaticBoxes(const std::vector<SceneBox>& boxes);
  void buildMultiBody(const RobotModel& model, const SimFrames& frames, bool flexible_ankles);
  void addColliders(const RobotModel& model, const SceneConfig& scene);
  void addAnkleBushes(const SimFrames& frames, const AnkleFlexibilityConfig& ankle, double dt);
  // `realistic_servo` null: the ideal plant's per-step gains of `ideal_servo`.
  void addServosAndLimits(const RobotModel& model, const ServoModelConfig* realistic_servo, const ServoConfig& ideal_servo,
                          double dt);

  btDefaultCollisionConfiguration collision_config{collisionPools()};
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  FactorisedContactSolver solver;  // Bullet's, with the robot's contact responses from `inertia` when it exists
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> statics;
  std::unique_ptr<btMultiBody> body;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;  // per sim body (0 = base)
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors;        // per joint
  std::vector<PdServoMotor*> pd_motors;                              // per joint, realistic plant's pd law
  std::unique_ptr<JointSpaceInertia> inertia;                        // their responses, once per step
  double position_gain = 0.0;                                        // of the other motors, per step
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
  std::vector<PrincipalFrame> principal;  // per sim body
  std::vector<int> joint_link;            // joint index -> Bullet link index
  std::vector<AnkleBush> bushes;          // [left, right] when the ankles are flexible
  std::vector<int> bush_foot_body;        // sim body of each bush's foot
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;

  // Sensor state: finite differences need the last step's values.
  struct FootHistory {
    Eigen::Vector3d previous_velocity_W = Eigen::Vector3d::Zero();  // of the foot's CoM
    Eigen::Vector3d previous_com_W = Eigen::Vector3d::Zero();       // realistic plant
  };
  FootHistory feet[2];  // [left, right]
  Eigen::Vector3d previous_imu_velocity_W = Eigen::Vector3d::Zero();
  bool has_previous_velocity = false;
  Configuration configuration;  // of the last refresh, preallocated (ideal plant's ankle sensors)
  KinematicsData kinematics;
  Eigen::VectorXd velocity;
  Eigen::MatrixXd point_jacobian;
};

void BulletWorld::Impl::configureSolver(const SceneConfig& scene, double dt) {
  btContactSolverInfo& info = world.getSolverInfo();
  info.m_numIterations = scene.solver_iterations;
  info.m_solverMode = SOLVER_USE_WARMSTARTING | SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_SIMD;
  info.m_timeStep = dt;
  world.setGravity(btVector3(0, 0, -kGravity_mps2));
}

void BulletWorld::Impl::addStaticBoxes(const std::vector<SceneBox>& boxes) {
  for (const SceneBox& box : boxes) {
    auto shape = std::make_unique<btBoxShape>(toBt(box.half_extents_m));
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape.get());
    btTransform T;
    T.setIdentity();
    T.setOrigin(toBt(box.centre_W));
    object->setWorldTransform(T);
    object->setFriction(1.0);  // Bullet multiplies coefficients: the robot's colliders carry `friction`
    object->setRollingFriction(0.0);
    world.addCollisionObject(object.get(), btBroadphaseProxy::StaticFilter,
                             btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
    shapes.push_back(std::move(shape));
    statics.push_back(std::move(object));
  }
}

// Bodies in the model's parent-first order; body b > 0 is Bullet link b - 1. A flexible ankle's
// foot hangs on a spherical joint (its bush), a jointed body on a revolute one.
void BulletWorld::Impl::buildMultiBody(const RobotModel& model, const SimFrames& frames, bool flexible_ankles) {
  const int num_links = static_cast<int>(model.bodies.size()) - 1;
  for (const auto& b : model.bodies) principal.push_back(principalFrame(b));
  const auto& root = model.bodies[0];
  body = std::make_unique<btMultiBody>(num_links, root.mass_kg, toBt(principal[0].inertia_diagonal), false, false);
  joint_link.assign(model.numJoints(), -1);
  for (int b = 1; b <= num_links; ++b) {
    const auto& link = model.bodies[b];
    const PrincipalFrame& pc = principal[link.parent];
    const PrincipalFrame& cc = principal[b];
    // Child CoM frame in the parent CoM frame at q = 0.
    const Eigen::Matrix3d R_pc = pc.X_body_com.linear().transpose() * link.X_parent_body.linear() * cc.X_body_com.linear();
    const btQuaternion rot_parent_to_this = toBt(Eigen::Quaterniond(R_pc.transpose()));
    const Eigen::Vector3d parent_com_to_pivot = pc.X_body_com.linear().transpose() *
                                                (link.X_parent_body.translation() - pc.X_body_com.translation());
    const Eigen::Vector3d pivot_to_com = cc.X_body_com.linear().transpose() * cc.X_body_com.translation();
    const bool flexible_foot = flexible_ankles && (b == frames.left_foot_body || b == frames.right_foot_body);
    if (flexible_foot) {
      body->setupSpherical(b - 1, link.mass_kg, toBt(cc.inertia_diagonal), link.parent - 1, rot_parent_to_this,
                           toBt(parent_com_to_pivot), toBt(pivot_to_com), true);
    } else if (link.joint >= 0) {
      const Eigen::Vector3d axis = cc.X_body_com.linear().transpose() * link.axis;
      body->setupRevolute(b - 1, link.mass_kg, toBt(cc.inertia_diagonal), link.parent - 1, rot_parent_to_this,
                          toBt(axis), toBt(parent_com_to_pivot), toBt(pivot_to_com), true);
      joint_link[link.joint] = b - 1;
    } else {
      body->setupFixed(b - 1, link.mass_kg, toBt(cc.inertia_diagonal), link.parent - 1, rot_parent_to_this,
                       toBt(parent_com_to_pivot), toBt(pivot_to_com), true);
    }
    body->getLink(b - 1).m_linkName = link.name.c_str();
  }
  body->finalizeMultiDof();
  body->setLinearDamping(0.0);
  body->setAngularDamping(0.0);
  body->setHasSelfCollision(false);
  body->setCanSleep(false);
  world.addMultiBody(body.get());
}

// One collider per body (Bullet solves a link's motor only if it has a collider), shapes expressed
// in the CoM frame; bodies without geometry collide with nothing.
void BulletWorld::Impl::addColliders(const RobotModel& model, const SceneConfig& scene) {
  const int num_bodies = static_cast<int>(model.bodies.size());
  for (int b = 0; b < num_bodies; ++b) {
    auto compound = std::make_unique<btCompoundShape>();
    const Eigen::Isometry3d X_com_body = principal[b].X_body_com.inverse();
    bool is_sole = false;
    for (const auto& c : model.collisions) {
      if (c.body != b) continue;
      std::unique_ptr<btCollisionShape> shape;
      switch (c.type) {
        case CollisionShape::Type::kBox:
          shape = std::make_unique<btBoxShape>(toBt(Eigen::Vector3d(0.5 * c.box_size_m)));
          is_sole = true;
          break;
        case CollisionShape::Type::kSphere:
          shape = std::make_unique<btSphereShape>(c.radius_m);
          break;
        case CollisionShape::Type::kCylinder:
          shape = std::make_unique<btCylinderShapeZ>(btVector3(c.radius_m, c.radius_m, 0.5 * c.length_m));
          break;
      }
      shape->setMargin(0.001);
      compound->addChildShape(toBt(X_com_body * c.X_body_shape), shape.get());
      shapes.push_back(std::move(shape));
    }
    auto collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), b - 1);
    collider->setCollisionShape(compound.get());
    collider->setFriction(scene.friction);
    collider->setRollingFriction(0.0);
    const bool has_shape = compound->getNumChildShapes() > 0;
    if (has_shape) collider->setContactStiffnessAndDamping(scene.contact_stiffness, scene.contact_damping);
    if (is_sole) collider->setCollisionFlags(collider->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
    world.addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter,
                             has_shape ? int(btBroadphaseProxy::StaticFilter) : 0);
    if (b == 0) body->setBaseCollider(collider.get());
    else body->getLink(b - 1).m_collider = collider.get();
    shapes.push_back(std::move(compound));
    colliders.push_back(std::move(collider));
  }
}

// Torques and (implicit law) damper rows along the sole axes, which are the foot body's axes.
void BulletWorld::Impl::addAnkleBushes(const SimFrames& frames, const AnkleFlexibilityConfig& ankle, double dt) {
  for (int foot : {frames.left_foot_body, frames.right_foot_body}) {
    const Eigen::Matrix3d R_sole_dof = principal[foot].X_body_com.linear();
    bushes.emplace_back(body.get(), foot - 1, R_sole_dof, ankle, dt);
    bush_foot_body.push_back(foot);
    if (bushes.back().rows() != nullptr) world.addMultiBodyConstraint(bushes.back().rows());
  }
}

// Per joint, a position servo (the torque-level PD or Bullet's motor with per-step gains) bounded
// by the URDF effort, then its limit constraint.
void BulletWorld::Impl::addServosAndLimits(const RobotModel& model, const ServoModelConfig* realistic_servo,
                                           const ServoConfig& ideal_servo, double dt) {
  const bool pd_law = realistic_servo != nullptr && realistic_servo->servo_law == ServoLaw::kTorquePd;
  const MotorStepGains realistic_gains = realistic_servo != nullptr ? motorStepGains(*realistic_servo, dt) : MotorStepGains{};
  position_gain = realistic_servo != nullptr ? realistic_gains.kp : ideal_servo.servo_position_gain;
  const double velocity_gain = realistic_servo != nullptr ? realistic_gains.kd : ideal_servo.servo_velocity_gain;
  if (pd_law) {
    // Every row of M⁻¹: each servo's dof, and the base's and the bushes' coordinates that a contact
    // Jacobian's path to the root also crosses (FactorisedContactSolver).
    inertia = std::make_unique<JointSpaceInertia>(*body);
    solver.useInertia(body.get(), inertia.get());
  }
  for (int j = 0; j < model.numJoints(); ++j) {
    const auto& joint = model.joints[j];
    std::unique_ptr<btMultiBodyJointMotor> motor;
    if (pd_law) {
      auto pd = std::make_unique<PdServoMotor>(body.get(), joint_link[j], pdServoGains(*realistic_servo, joint.effort_limit_nm),
                                               dt, inertia.get());
      pd_motors.push_back(pd.get());
      motor = std::move(pd);
    } else {
      motor = std::make_unique<btMultiBodyJointMotor>(body.get(), joint_link[j], 0.0, joint.effort_limit_nm * dt);
      motor->setPositionTarget(0.0, position_gain);
      motor->setVelocityTarget(0.0, velocity_gain);
    }
    world.addMultiBodyConstraint(motor.get());
    motors.push_back(std::move(motor));
    auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(body.get(), joint_link[j], joint.lower_rad, joint.upper_rad);
    world.addMultiBodyConstraint(limit.get());
    limits.push_back(std::move(limit));
  }
}

BulletWorld::BulletWorld(const std::string& urdf_path, const SceneConfig& scene, const SensorNoiseConfig& noise,
                         const ServoConfig& servo, const std::vector<std::pair<std::string, double>>& locked_joints,
                         const PlantConfig& plant)
    : SimWorldBase(urdf_path, scene, noise, servo, locked_joints, plant), impl_(std::make_unique<Impl>(sim_model_)) {
  Impl& w = *impl_;
  w.configureSolver(scene_, dt_);
  w.addStaticBoxes(sceneBoxes(scene_));
  w.buildMultiBody(sim_model_, frames_, flexibleAnkles());
  w.addColliders(sim_model_, scene_);
  if (flexibleAnkles()) w.addAnkleBushes(frames_, plant_.ankle, dt_);
  w.addServosAndLimits(sim_model_, realistic() ? &plant_.servo : nullptr, servo_, dt_);
  reset(Configuration(sim_model_));
}

BulletWorld::~BulletWorld() = default;

void BulletWorld::setConfiguration(const Configuration& q) {
  Impl& w = *impl_;
  Eigen::Isometry3d X_W_root = Eigen::Isometry3d::Identity();
  X_W_root.linear() = q.base_orientation_W.normalized().toRotationMatrix();
  X_W_root.translation() = q.base_position_W;
  const Eigen::Isometry3d X_W_com = X_W_root * w.principal[0].X_body_com;
  w.body->setBaseWorldTransform(toBt(X_W_com));
  w.body->setBaseVel(btVector3(0, 0, 0));
  w.body->setBaseOmega(btVector3(0, 0, 0));
  for (int j = 0; j < sim_model_.numJoints(); ++j) {
    w.body->setJointPos(w.joint_link[j], q.joints_rad[j]);
    w.body->setJointVel(w.joint_link[j], 0.0);
  }
  for (int foot : w.bush_foot_body) {
    const double rest[4] = {0.0, 0.0, 0.0, 1.0};
    const double still[3] = {0.0, 0.0, 0.0};
    w.body->setJointPosMultiDof(foot - 1, rest);
    w.body->setJointVelMultiDof(foot - 1, still);
  }
  w.body->forwardKinematics(w.scratch_q, w.scratch_m);
  w.body->updateCollisionObjectWorldTransforms(w.scratch_q, w.scratch_m);
}

void BulletWorld::restartEngine() {
  impl_->has_previous_velocity = false;
  for (auto& bush : impl_->bushes) bush.reset();
  impl_->world.getBroadphase()->resetPool(&impl_->dispatcher);
}

void BulletWorld::applyServoTargets(const Eigen::VectorXd& targets_rad) {
  Impl& w = *impl_;
  if (!w.pd_motors.empty()) {
    for (int j = 0; j < sim_model_.numJoints(); ++j) w.pd_motors[j]->setTarget(targets_rad[j]);
    return;
  }
  for (int j = 0; j < sim_model_.numJoints(); ++j) w.motors[j]->setPositionTarget(targets_rad[j], w.position_gain);
}

void BulletWorld::advance() {
  Impl& w = *impl_;
  for (auto& bush : w.bushes) bush.apply();
  forEachActivePush([&](const Push& p, int b) {
    if (b == 0) w.body->addBaseForce(toBt(p.force_W()));
    else w.body->addLinkForce(b - 1, toBt(p.force_W()));
  });
  if (w.inertia) w.inertia->invalidate();  // the first contact or servo row of this step refactorises M
  w.world.stepSimulation(dt_, 0, dt_);
}

Eigen::Vector3d BulletWorld::ankleDeflection(bool left) const {
  const Impl& w = *impl_;
  if (w.bushes.empty()) return Eigen::Vector3d::Zero();
  return w.bushes[left ? 0 : 1].deflection();
}

Eigen::Vector3d BulletWorld::ankleBushTorque(bool left) const {
  const Impl& w = *impl_;
  if (w.bushes.empty()) return Eigen::Vector3d::Zero();
  return w.bushes[left ? 0 : 1].torque();
}

void BulletWorld::readConfiguration(Configuration& q) const {
  const Impl& w = *impl_;
  const Eigen::Isometry3d X_W_root = toEigen(w.body->getBaseWorldTransform()) * w.principal[0].X_body_com.inverse();
  q.base_position_W = X_W_root.translation();
  q.base_orientation_W = Eigen::Quaterniond(X_W_root.linear());
  for (int j = 0; j < sim_model_.numJoints(); ++j) q.joints_rad[j] = w.body->getJointPos(w.joint_link[j]);
}

Eigen::Isometry3d BulletWorld::bodyPose(int sim_body) const {
  const Impl& w = *impl_;
  const btTransform T = sim_body == 0 ? w.body->getBaseWorldTransform()
                                      : w.body->getLink(sim_body - 1).m_cachedWorldTransform;
  return toEigen(T) * w.principal[sim_body].X_body_com.inverse();
}

double BulletWorld::engineMass_kg() const {
  const btMultiBody& body = *impl_->body;
  double mass = body.getBaseMass();
  for (int i = 0; i < body.getNumLinks(); ++i) mass += body.getLinkMass(i);
  return mass;
}

// Bullet's link frames are the links' centres of mass.
Eigen::Vector3d BulletWorld::engineCom_W() const {
  const btMultiBody& body = *impl_->body;
  Eigen::Vector3d moment = body.getBaseMass() * toEigen(body.getBaseWorldTransform().getOrigin());
  for (int i = 0; i < body.getNumLinks(); ++i)
    moment += body.getLinkMass(i) * toEigen(body.getLink(i).m_cachedWorldTransform.getOrigin());
  return moment / engineMass_kg();
}

void BulletWorld::refresh() {
  Impl& w = *impl_;
  refreshTruth();
  if (realistic()) {
    for (size_t i = 0; i < w.bushes.size(); ++i) w.bushes[i].setDeflection(footRotationFromRest(w.bush_foot_body[i]));
    readJoints(fresh_);
    readRealisticAnkles(fresh_);
    readImu(fresh_);
    publishRealisticReadings();
  } else {
    readJoints(sensors_);
    readIdealAnkles(sensors_);
    readImu(sensors_);
    publishIdealReadings();
  }
}

// Base state, and the contact wrenches from the manifolds' impulses over the last step.
void BulletWorld::refreshTruth() {
  Impl& w = *impl_;
  const Eigen::Isometry3d X_W_root = bodyPose(0);
  truth_.base_position_W = X_W_root.translation();
  truth_.base_orientation_W = Eigen::Quaterniond(X_W_root.linear());
  const Eigen::Vector3d omega_W = toEigen(w.body->getBaseOmega());
  const Eigen::Vector3d com_velocity_W = toEigen(w.body->getBaseVel());
  const Eigen::Vector3d base_com_W = toEigen(w.body->getBaseWorldTransform().getOrigin());
  truth_.base_angular_velocity_W = omega_W;
  truth_.base_velocity_W = com_velocity_W + omega_W.cross(X_W_root.translation() - base_com_W);

  const Eigen::Vector3d left_sole_W = framePose(frames_.left_sole_frame).translation();
  const Eigen::Vector3d right_sole_W = framePose(frames_.right_sole_frame).translation();
  clearContacts(truth_);
  const int num_manifolds = w.dispatcher.getNumManifolds();
  for (int m = 0; m < num_manifolds; ++m) {
    const btPersistentManifold* manifold = w.dispatcher.getManifoldByIndexInternal(m);
    const auto* a = btMultiBodyLinkCollider::upcast(manifold->getBody0());
    const auto* b = btMultiBodyLinkCollider::upcast(manifold->getBody1());
    const bool robot_is_a = a != nullptr && a->m_multiBody == w.body.get();
    const auto* robot = robot_is_a ? a : b;
    if (robot == nullptr || robot->m_multiBody != w.body.get()) continue;
    const int sim_body = robot->m_link + 1;
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      const btManifoldPoint& pt = manifold->getContactPoint(p);
      if (pt.getDistance() > 0.0 && pt.getAppliedImpulse() <= 0.0) continue;
      // Impulses act on body A along the normal (from B to A) and the friction directions.
      Eigen::Vector3d impulse = toEigen(pt.m_normalWorldOnB) * pt.getAppliedImpulse() +
                                toEigen(pt.m_lateralFrictionDir1) * pt.m_appliedImpulseLateral1 +
                                toEigen(pt.m_lateralFrictionDir2) * pt.m_appliedImpulseLateral2;
      if (!robot_is_a) impulse = -impulse;
      const Eigen::Vector3d force = impulse / dt_;
      const Eigen::Vector3d point = toEigen(robot_is_a ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
      addContact(truth_, sim_model_, frames_, left_sole_W, right_sole_W, sim_body, point, force);
    }
  }

  // Motor impulses exist only once the solver has run.
  for (int j = 0; j < sim_model_.numJoints(); ++j)
    truth_.joint_torques_nm[j] = time_s_ > 0.0 ? w.motors[j]->getAppliedImpulse(0) / dt_ : 0.0;
}

void BulletWorld::readJoints(SensorReadings& r) const {
  const Impl& w = *impl_;
  for (int j = 0; j < sim_model_.numJoints(); ++j) {
    r.joint_positions_rad[j] = w.body->getJointPos(w.joint_link[j]);
    r.joint_velocities_rad_s[j] = w.body->getJointVel(w.joint_link[j]);
  }
}

// The ideal plant's ankle sensors. Bullet's joint feedback on the ankle-to-foot joint was measured
// to agree with the manifolds at rest but to drift by up to 100 N while walking, so the sensor is
// modelled from the foot's own Newton equation (wrenchAcrossSensor), the foot's CoM velocity from
// the controller's kinematics on the engine's state, its acceleration the difference of two steps.
void BulletWorld::readIdealAnkles(SensorReadings& r) {
  Impl& w = *impl_;
  readConfiguration(w.configuration);
  forwardKinematics(sim_model_, w.configuration, w.kinematics);
  w.velocity.head<3>() = toEigen(w.body->getBaseOmega());
  w.velocity.segment<3>(3) = truth_.base_velocity_W;
  for (int j = 0; j < sim_model_.numJoints(); ++j) w.velocity[6 + j] = w.body->getJointVel(w.joint_link[j]);
  for (const bool left : {true, false}) {
    const int foot_body = frames_.footBody(left);
    const Eigen::Vector3d com_W = w.kinematics.com_W[foot_body];
    pointJacobian(sim_model_, w.kinematics, foot_body, com_W, w.point_jacobian);
    const Eigen::Vector3d velocity = w.point_jacobian * w.velocity;
    Eigen::Vector3d& previous_velocity = w.feet[left ? 0 : 1].previous_velocity_W;
    const Eigen::Vector3d accel = w.has_previous_velocity ? Eigen::Vector3d((velocity - previous_velocity) / dt_)
                                                          : Eigen::Vector3d::Zero();
    previous_velocity = velocity;
    const Eigen::Isometry3d X_W_sensor = w.kinematics.X_W_body[foot_body] * sim_model_.frames[frames_.sensorFrame(left)].X_body_frame;
    const Eigen::Vector3d sole_W = framePose(frames_.soleFrame(left)).translation();
    (left ? r.left_ankle_wrench : r.right_ankle_wrench) =
        wrenchAcrossSensor(left ? truth_.left_contact_wrench_W : truth_.right_contact_wrench_W, sole_W, com_W,
                           sim_model_.bodies[foot_body].mass_kg, accel, X_W_sensor);
  }
}

// The realistic plant's ankle sensors. The sensor sits above the bush, on the ankle link: it reads
// the wrench that crosses it (wrenchAcrossSensor) in the ankle link's frame (where the controller's
// model puts it). The foot's acceleration is the second difference of its CoM position, which
// Bullet integrates exactly from the step's velocities.
void BulletWorld::readRealisticAnkles(SensorReadings& r) {
  Impl& w = *impl_;
  for (const bool left : {true, false}) {
    const int foot_body = frames_.footBody(left);
    Impl::FootHistory& history = w.feet[left ? 0 : 1];
    const Eigen::Isometry3d X_W_foot = bodyPose(foot_body);
    const Eigen::Vector3d com_W = X_W_foot * sim_model_.bodies[foot_body].com_B;
    const Eigen::Vector3d previous_velocity = w.has_previous_velocity ? history.previous_velocity_W : Eigen::Vector3d::Zero();
    const Eigen::Vector3d velocity = w.has_previous_velocity ? Eigen::Vector3d((com_W - history.previous_com_W) / dt_)
                                                             : Eigen::Vector3d::Zero();
    const Eigen::Vector3d accel = w.has_previous_velocity ? Eigen::Vector3d((velocity - previous_velocity) / dt_)
                                                          : Eigen::Vector3d::Zero();
    history.previous_com_W = com_W;
    history.previous_velocity_W = velocity;
    const auto& foot = sim_model_.bodies[foot_body];
    const Eigen::Isometry3d X_W_sensor = bodyPose(foot.parent) * foot.X_parent_body *
                                         sim_model_.frames[frames_.sensorFrame(left)].X_body_frame;
    const Eigen::Vector3d sole_W = (X_W_foot * sim_model_.frames[frames_.soleFrame(left)].X_body_frame).translation();
    (left ? r.left_ankle_wrench : r.right_ankle_wrench) =
        wrenchAcrossSensor(left ? truth_.left_contact_wrench_W : truth_.right_contact_wrench_W, sole_W, com_W,
                           foot.mass_kg, accel, X_W_sensor);
  }
}

// The IMU on the root body: orientation, angular velocity and proper acceleration (the difference
// of two steps' velocities) in its frame. Read after the ankles (it closes the step's differences).
void BulletWorld::readImu(SensorReadings& r) {
  Impl& w = *impl_;
  const Eigen::Isometry3d X_W_imu = framePose(frames_.imu_frame);
  const Eigen::Vector3d omega_W = toEigen(w.body->getBaseOmega());
  const Eigen::Vector3d com_velocity_W = toEigen(w.body->getBaseVel());
  const Eigen::Vector3d base_com_W = toEigen(w.body->getBaseWorldTransform().getOrigin());
  const Eigen::Vector3d imu_velocity_W = com_velocity_W + omega_W.cross(X_W_imu.translation() - base_com_W);
  const Eigen::Vector3d accel_W = w.has_previous_velocity
                                      ? Eigen::Vector3d((imu_velocity_W - w.previous_imu_velocity_W) / dt_)
                                      : Eigen::Vector3d::Zero();
  w.previous_imu_velocity_W = imu_velocity_W;
  w.has_previous_velocity = true;
  const Eigen::Matrix3d R_imu_W = X_W_imu.linear().transpose();
  r.imu_angular_velocity = R_imu_W * omega_W;
  r.imu_linear_acceleration = R_imu_W * (accel_W + Eigen::Vector3d(0, 0, kGravity_mps2));
  r.imu_orientation_W = Eigen::Quaterniond(X_W_imu.linear());
}

}  // namespace stairlab
