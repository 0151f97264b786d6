#include "runner/sim/BulletWorld.h"
#include "runner/sim/DelayLine.h"
#include "runner/sim/RealisticSensorChain.h"

#include "runner/sim/AnkleBush.h"
#include "runner/sim/PdServoMotor.h"
#include "stabilizer/Pendulum.h"

#include <algorithm>
#include <cmath>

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

}  // namespace

struct BulletWorld::Impl {
  explicit Impl(const RobotModel& model)
      : configuration(model), kinematics(model), velocity(Eigen::VectorXd::Zero(model.numVelocities())),
        point_jacobian(3, model.numVelocities()) {}
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> statics;
  std::unique_ptr<btMultiBody> body;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;  // per sim body (0 = base)
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors;        // per joint
  std::vector<PdServoMotor*> pd_motors;                              // per joint, realistic plant's pd law
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
  std::vector<PrincipalFrame> principal;  // per sim body
  std::vector<int> joint_link;            // joint index -> Bullet link index
  Configuration configuration;  // of the last refresh, preallocated
  KinematicsData kinematics;
  Eigen::VectorXd velocity;
  Eigen::MatrixXd point_jacobian;
  Eigen::Vector3d previous_left_foot_velocity_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_right_foot_velocity_W = Eigen::Vector3d::Zero();
  int left_foot_body = -1, right_foot_body = -1;
  int left_sole_frame = -1, right_sole_frame = -1;
  int left_sensor_frame = -1, right_sensor_frame = -1;
  int imu_frame = -1;
  Eigen::Vector3d previous_imu_velocity_W = Eigen::Vector3d::Zero();
  bool has_previous_velocity = false;
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;

  // Realistic plant.
  std::vector<AnkleBush> bushes;                               // [left, right] when the ankles are flexible
  std::vector<int> bush_foot_body;                            // sim body of each bush's foot
  Eigen::VectorXd commanded_targets;                          // last setJointTargets, clamped
  DelayLine<Eigen::VectorXd> target_delay;                   // targets of the last physics steps
  RealisticSensorChain sensor_chain;                          // filters, offsets, noise, latency
  SensorReadings fresh;                                       // this step's true reading, then noisy
  Eigen::Vector3d previous_left_foot_com_W = Eigen::Vector3d::Zero(), previous_right_foot_com_W = Eigen::Vector3d::Zero();

  ~Impl() {
    for (auto& m : motors) world.removeMultiBodyConstraint(m.get());
    for (auto& l : limits) world.removeMultiBodyConstraint(l.get());
    for (auto& c : colliders) world.removeCollisionObject(c.get());
    for (auto& s : statics) world.removeCollisionObject(s.get());
    if (body) world.removeMultiBody(body.get());
  }
};

BulletWorld::BulletWorld(const std::string& urdf_path, const SceneConfig& scene, const SensorNoiseConfig& noise,
                         const ServoConfig& servo, const std::vector<std::pair<std::string, double>>& locked_joints,
                         const PlantConfig& plant)
    : scene_(scene),
      noise_(noise),
      servo_(servo),
      plant_(plant),
      sim_model_(loadRobotModel(urdf_path, RobotModelOptions{{"l_foot", "r_foot"}, locked_joints})),
      dt_(1.0 / scene.physics_rate_hz),
      rng_(noise.noise_seed),
      impl_(std::make_unique<Impl>(sim_model_)) {
  Impl& w = *impl_;
  w.left_foot_body = sim_model_.bodyIndex("l_foot");
  w.right_foot_body = sim_model_.bodyIndex("r_foot");
  w.left_sole_frame = sim_model_.requireFrame("l_sole");
  w.right_sole_frame = sim_model_.requireFrame("r_sole");
  w.left_sensor_frame = sim_model_.requireFrame("LeftFootForceSensor");
  w.right_sensor_frame = sim_model_.requireFrame("RightFootForceSensor");
  w.imu_frame = sim_model_.requireFrame("imu");
  if (w.left_foot_body < 0 || w.right_foot_body < 0)
    throw std::runtime_error(urdf_path + ": missing foot links 'l_foot'/'r_foot' below the ankle sensors");

  btContactSolverInfo& info = w.world.getSolverInfo();
  info.m_numIterations = scene.solver_iterations;
  info.m_solverMode = SOLVER_USE_WARMSTARTING | SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_SIMD;
  info.m_timeStep = dt_;
  w.world.setGravity(btVector3(0, 0, -kGravity_mps2));

  // Static world: ground slab and one block per step, each from the ground up to its tread.
  auto addStaticBox = [&](const Eigen::Vector3d& half_extents, const Eigen::Vector3d& centre) {
    auto shape = std::make_unique<btBoxShape>(toBt(half_extents));
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape.get());
    btTransform T;
    T.setIdentity();
    T.setOrigin(toBt(centre));
    object->setWorldTransform(T);
    object->setFriction(1.0);  // Bullet multiplies coefficients: the robot's colliders carry `friction`
    object->setRollingFriction(0.0);
    w.world.addCollisionObject(object.get(), btBroadphaseProxy::StaticFilter,
                               btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
    w.shapes.push_back(std::move(shape));
    w.statics.push_back(std::move(object));
  };
  addStaticBox({20.0, 20.0, 0.5}, {0.0, 0.0, -0.5});
  for (int k = 1; k <= scene.num_steps; ++k) {
    const double x0 = riserX(scene, k);
    const double depth = k == scene.num_steps ? scene.landing_length_m : scene.step_length_m;
    const double height = k * scene.step_height_m;
    if (height <= 0.0) continue;  // a zero rise leaves flat ground
    addStaticBox({0.5 * depth, 0.5 * scene.step_width_m, 0.5 * height}, {x0 + 0.5 * depth, 0.0, 0.5 * height});
  }

  // The multibody: bodies in the model's parent-first order; body b > 0 is Bullet link b - 1.
  const int num_links = static_cast<int>(sim_model_.bodies.size()) - 1;
  for (const auto& b : sim_model_.bodies) w.principal.push_back(principalFrame(b));
  const auto& root = sim_model_.bodies[0];
  w.body = std::make_unique<btMultiBody>(num_links, root.mass_kg, toBt(w.principal[0].inertia_diagonal), false, false);
  w.joint_link.assign(sim_model_.numJoints(), -1);
  for (int b = 1; b <= num_links; ++b) {
    const auto& body = sim_model_.bodies[b];
    const PrincipalFrame& pc = w.principal[body.parent];
    const PrincipalFrame& cc = w.principal[b];
    // Child CoM frame in the parent CoM frame at q = 0.
    const Eigen::Matrix3d R_pc = pc.X_body_com.linear().transpose() * body.X_parent_body.linear() * cc.X_body_com.linear();
    const btQuaternion rot_parent_to_this = toBt(Eigen::Quaterniond(R_pc.transpose()));
    const Eigen::Vector3d parent_com_to_pivot = pc.X_body_com.linear().transpose() *
                                                (body.X_parent_body.translation() - pc.X_body_com.translation());
    const Eigen::Vector3d pivot_to_com = cc.X_body_com.linear().transpose() * cc.X_body_com.translation();
    const bool flexible_foot = realistic() && plant_.ankle.ankle_flexibility &&
                               (b == w.left_foot_body || b == w.right_foot_body);
    if (flexible_foot) {
      w.body->setupSpherical(b - 1, body.mass_kg, toBt(cc.inertia_diagonal), body.parent - 1, rot_parent_to_this,
                             toBt(parent_com_to_pivot), toBt(pivot_to_com), true);
    } else if (body.joint >= 0) {
      const Eigen::Vector3d axis = cc.X_body_com.linear().transpose() * body.axis;
      w.body->setupRevolute(b - 1, body.mass_kg, toBt(cc.inertia_diagonal), body.parent - 1, rot_parent_to_this,
                            toBt(axis), toBt(parent_com_to_pivot), toBt(pivot_to_com), true);
      w.joint_link[body.joint] = b - 1;
    } else {
      w.body->setupFixed(b - 1, body.mass_kg, toBt(cc.inertia_diagonal), body.parent - 1, rot_parent_to_this,
                         toBt(parent_com_to_pivot), toBt(pivot_to_com), true);
    }
    w.body->getLink(b - 1).m_linkName = body.name.c_str();
  }
  w.body->finalizeMultiDof();
  w.body->setLinearDamping(0.0);
  w.body->setAngularDamping(0.0);
  w.body->setHasSelfCollision(false);
  w.body->setCanSleep(false);
  w.world.addMultiBody(w.body.get());

  // Colliders: one per body (Bullet solves a link's motor only if it has a collider), shapes
  // expressed in the CoM frame; bodies without geometry collide with nothing.
  for (int b = 0; b <= num_links; ++b) {
    auto compound = std::make_unique<btCompoundShape>();
    const Eigen::Isometry3d X_com_body = w.principal[b].X_body_com.inverse();
    bool is_sole = false;
    for (const auto& c : sim_model_.collisions) {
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
      w.shapes.push_back(std::move(shape));
    }
    auto collider = std::make_unique<btMultiBodyLinkCollider>(w.body.get(), b - 1);
    collider->setCollisionShape(compound.get());
    collider->setFriction(scene.friction);
    collider->setRollingFriction(0.0);
    const bool has_shape = compound->getNumChildShapes() > 0;
    if (has_shape) collider->setContactStiffnessAndDamping(scene.contact_stiffness, scene.contact_damping);
    if (is_sole) collider->setCollisionFlags(collider->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
    w.world.addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter,
                               has_shape ? int(btBroadphaseProxy::StaticFilter) : 0);
    if (b == 0) w.body->setBaseCollider(collider.get());
    else w.body->getLink(b - 1).m_collider = collider.get();
    w.shapes.push_back(std::move(compound));
    w.colliders.push_back(std::move(collider));
  }

  // Ankle bushes: rows along the sole axes, which are the foot body's axes.
  if (realistic() && plant_.ankle.ankle_flexibility) {
    for (int foot : {w.left_foot_body, w.right_foot_body}) {
      const Eigen::Matrix3d R_sole_dof = w.principal[foot].X_body_com.linear();
      w.bushes.emplace_back(w.body.get(), foot - 1, R_sole_dof, plant_.ankle);
      w.bush_foot_body.push_back(foot);
    }
  }

  // Position servos and joint limits.
  const MotorStepGains realistic_gains = motorStepGains(plant_.servo, dt_);
  const double position_gain = realistic() ? realistic_gains.kp : servo_.servo_position_gain;
  const double velocity_gain = realistic() ? realistic_gains.kd : servo_.servo_velocity_gain;
  for (int j = 0; j < sim_model_.numJoints(); ++j) {
    const auto& joint = sim_model_.joints[j];
    std::unique_ptr<btMultiBodyJointMotor> motor;
    if (realistic() && plant_.servo.servo_law == ServoLaw::kTorquePd) {
      auto pd = std::make_unique<PdServoMotor>(w.body.get(), w.joint_link[j],
                                               pdServoGains(plant_.servo, joint.effort_limit_nm), dt_);
      w.pd_motors.push_back(pd.get());
      motor = std::move(pd);
    } else {
      motor = std::make_unique<btMultiBodyJointMotor>(w.body.get(), w.joint_link[j], 0.0, joint.effort_limit_nm * dt_);
      motor->setPositionTarget(0.0, position_gain);
      motor->setVelocityTarget(0.0, velocity_gain);
    }
    w.world.addMultiBodyConstraint(motor.get());
    w.motors.push_back(std::move(motor));
    auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(w.body.get(), w.joint_link[j], joint.lower_rad,
                                                                   joint.upper_rad);
    w.world.addMultiBodyConstraint(limit.get());
    w.limits.push_back(std::move(limit));
  }
  sensors_.joint_positions_rad = Eigen::VectorXd::Zero(sim_model_.numJoints());
  sensors_.joint_velocities_rad_s = Eigen::VectorXd::Zero(sim_model_.numJoints());
  truth_.joint_torques_nm = Eigen::VectorXd::Zero(sim_model_.numJoints());
  if (realistic()) {
    const int n = sim_model_.numJoints();
    w.commanded_targets = Eigen::VectorXd::Zero(n);
    w.target_delay.start(plant_.servo.command_latency_s, dt_, Eigen::VectorXd::Zero(n));
    w.fresh = sensors_;
    // Per-run constant offsets, drawn once from the seeded generator.
    w.sensor_chain.start(plant_.sensors, dt_, sensors_, rng_);
  }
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

void BulletWorld::reset(const Configuration& q) {
  Impl& w = *impl_;
  setConfiguration(q);
  setJointTargets(q.joints_rad);
  if (realistic()) {
    w.target_delay.fill(w.commanded_targets);
    applyMotorTargets(w.commanded_targets);
    w.sensor_chain.restart();
  }
  time_s_ = 0.0;
  w.has_previous_velocity = false;
  w.world.getBroadphase()->resetPool(&w.dispatcher);
  refresh();
}

void BulletWorld::applyMotorTargets(const Eigen::VectorXd& targets_rad) {
  if (!impl_->pd_motors.empty()) {
    for (int j = 0; j < sim_model_.numJoints(); ++j) impl_->pd_motors[j]->setTarget(targets_rad[j]);
    return;
  }
  const double kp = motorStepGains(plant_.servo, dt_).kp;
  for (int j = 0; j < sim_model_.numJoints(); ++j) impl_->motors[j]->setPositionTarget(targets_rad[j], kp);
}

void BulletWorld::setJointTargets(const Eigen::VectorXd& targets_rad) {
  if (realistic()) {
    clampToJointLimits(sim_model_, targets_rad, impl_->commanded_targets);
    return;
  }
  for (int j = 0; j < sim_model_.numJoints(); ++j) {
    const auto& joint = sim_model_.joints[j];
    impl_->motors[j]->setPositionTarget(std::clamp(targets_rad[j], joint.lower_rad, joint.upper_rad),
                                        servo_.servo_position_gain);
  }
}

void BulletWorld::step() {
  Impl& w = *impl_;
  if (realistic()) {
    // The servos get the targets commanded command_latency_s ago (whole physics steps).
    applyMotorTargets(w.target_delay.push(w.commanded_targets));
    for (auto& bush : w.bushes) bush.apply();
  }
  for (size_t i = 0; i < pushes_.size(); ++i) {
    const Push& p = pushes_[i];
    if (!p.activeAt(time_s_)) continue;
    const int b = push_bodies_[i];
    if (b == 0) w.body->addBaseForce(toBt(p.force_W()));
    else w.body->addLinkForce(b - 1, toBt(p.force_W()));
  }
  w.world.stepSimulation(dt_, 0, dt_);
  time_s_ += dt_;
  refresh();
}

void BulletWorld::setPushes(const std::vector<Push>& pushes) {
  push_bodies_ = pushBodies(sim_model_, pushes);
  pushes_ = pushes;
}

void BulletWorld::updateAnkleDeflections() {
  Impl& w = *impl_;
  for (size_t i = 0; i < w.bushes.size(); ++i) {
    const int foot = w.bush_foot_body[i];
    const auto& body = sim_model_.bodies[foot];
    const Eigen::Matrix3d R_rest = bodyPose(body.parent).linear() * body.X_parent_body.linear();
    const Eigen::AngleAxisd relative(R_rest.transpose() * bodyPose(foot).linear());
    w.bushes[i].setDeflection(relative.angle() * relative.axis());
  }
}

Eigen::Vector3d BulletWorld::calibratedGyroBias(double reading_period_s) const {
  if (!realistic()) return Eigen::Vector3d::Zero();
  return impl_->sensor_chain.gyroCalibration(noise_.noise_seed, reading_period_s);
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

Configuration BulletWorld::configuration() const {
  Configuration q(sim_model_);
  readConfiguration(q);
  return q;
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
  refreshTruth();
  if (realistic()) {
    updateAnkleDeflections();
    refreshRealisticSensors();
  } else {
    refreshIdealSensors();
  }
}

void BulletWorld::refreshTruth() {
  Impl& w = *impl_;
  // Ground truth: base state and contact wrenches from the manifolds.
  const Eigen::Isometry3d X_W_root = bodyPose(0);
  truth_.base_position_W = X_W_root.translation();
  truth_.base_orientation_W = Eigen::Quaterniond(X_W_root.linear());
  const Eigen::Vector3d omega_W = toEigen(w.body->getBaseOmega());
  const Eigen::Vector3d com_velocity_W = toEigen(w.body->getBaseVel());
  const Eigen::Vector3d base_com_W = toEigen(w.body->getBaseWorldTransform().getOrigin());
  truth_.base_angular_velocity_W = omega_W;
  truth_.base_velocity_W = com_velocity_W + omega_W.cross(X_W_root.translation() - base_com_W);

  const Eigen::Isometry3d X_W_lsole = bodyPose(sim_model_.frames[w.left_sole_frame].body) *
                                      sim_model_.frames[w.left_sole_frame].X_body_frame;
  const Eigen::Isometry3d X_W_rsole = bodyPose(sim_model_.frames[w.right_sole_frame].body) *
                                      sim_model_.frames[w.right_sole_frame].X_body_frame;
  truth_.left_contact_wrench_W.setZero();
  truth_.right_contact_wrench_W.setZero();
  truth_.left_contact_points = truth_.right_contact_points = 0;
  truth_.non_foot_contact.clear();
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
      if (sim_body == w.left_foot_body || sim_body == w.right_foot_body) {
        const bool left = sim_body == w.left_foot_body;
        Vector6d& wrench = left ? truth_.left_contact_wrench_W : truth_.right_contact_wrench_W;
        const Eigen::Vector3d origin = (left ? X_W_lsole : X_W_rsole).translation();
        wrench.head<3>() += (point - origin).cross(force);
        wrench.tail<3>() += force;
        (left ? truth_.left_contact_points : truth_.right_contact_points)++;
      } else if (force.norm() > 0.0 && truth_.non_foot_contact.empty()) {
        truth_.non_foot_contact = sim_model_.bodies[sim_body].name;
        truth_.non_foot_contact_point_W = point;
      }
    }
  }

  // Motor impulses exist only once the solver has run.
  for (int j = 0; j < sim_model_.numJoints(); ++j)
    truth_.joint_torques_nm[j] = time_s_ > 0.0 ? w.motors[j]->getAppliedImpulse(0) / dt_ : 0.0;
}

void BulletWorld::refreshIdealSensors() {
  Impl& w = *impl_;
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto noisy = [&](double sigma) { return sigma > 0.0 ? sigma * gauss(rng_) : 0.0; };
  const Eigen::Isometry3d X_W_root = bodyPose(0);
  const Eigen::Vector3d omega_W = toEigen(w.body->getBaseOmega());
  const Eigen::Vector3d com_velocity_W = toEigen(w.body->getBaseVel());
  const Eigen::Vector3d base_com_W = toEigen(w.body->getBaseWorldTransform().getOrigin());
  const Eigen::Isometry3d X_W_lsole = bodyPose(sim_model_.frames[w.left_sole_frame].body) *
                                      sim_model_.frames[w.left_sole_frame].X_body_frame;
  const Eigen::Isometry3d X_W_rsole = bodyPose(sim_model_.frames[w.right_sole_frame].body) *
                                      sim_model_.frames[w.right_sole_frame].X_body_frame;

  // Encoders.
  for (int j = 0; j < sim_model_.numJoints(); ++j) {
    sensors_.joint_positions_rad[j] = w.body->getJointPos(w.joint_link[j]) + noisy(noise_.encoder_noise_rad);
    sensors_.joint_velocities_rad_s[j] = w.body->getJointVel(w.joint_link[j]);
  }

  // Ankle force sensors. Bullet's joint feedback on the ankle-to-foot joint was measured to agree
  // with the manifolds at rest but to drift by up to 100 N while walking, so the sensor is modelled
  // from the foot's own Newton equation: what crosses the sensor is the ground's wrench on the foot
  // minus the foot's inertial force m a (its static weight removed, as a calibrated sensor does);
  // the foot's rotational inertia (< 0.05 N m at the accelerations seen) is neglected.
  readConfiguration(w.configuration);
  forwardKinematics(sim_model_, w.configuration, w.kinematics);
  w.velocity.head<3>() = omega_W;
  w.velocity.segment<3>(3) = truth_.base_velocity_W;
  for (int j = 0; j < sim_model_.numJoints(); ++j) w.velocity[6 + j] = w.body->getJointVel(w.joint_link[j]);
  auto ankleWrench = [&](int foot_body, int sensor_frame, const Vector6d& contact_W, const Eigen::Vector3d& sole_W,
                         Eigen::Vector3d& previous_velocity) {
    const Eigen::Vector3d com_W = w.kinematics.com_W[foot_body];
    pointJacobian(sim_model_, w.kinematics, foot_body, com_W, w.point_jacobian);
    const Eigen::Vector3d velocity = w.point_jacobian * w.velocity;
    const Eigen::Vector3d accel = w.has_previous_velocity ? Eigen::Vector3d((velocity - previous_velocity) / dt_)
                                                          : Eigen::Vector3d::Zero();
    previous_velocity = velocity;
    const double mass = sim_model_.bodies[foot_body].mass_kg;
    const Eigen::Isometry3d X_W_sensor = w.kinematics.X_W_body[foot_body] * sim_model_.frames[sensor_frame].X_body_frame;
    const Eigen::Vector3d s = X_W_sensor.translation();
    const Eigen::Vector3d force_W = contact_W.tail<3>() - mass * accel;
    const Eigen::Vector3d torque_W = contact_W.head<3>() + (sole_W - s).cross(contact_W.tail<3>()) -
                                     (com_W - s).cross(mass * accel);
    Vector6d wrench;
    wrench.head<3>() = X_W_sensor.linear().transpose() * torque_W;
    wrench.tail<3>() = X_W_sensor.linear().transpose() * force_W;
    for (int i = 0; i < 3; ++i) {
      wrench[i] += noisy(noise_.torque_noise_nm);
      wrench[3 + i] += noisy(noise_.force_noise_n);
    }
    return wrench;
  };
  sensors_.left_ankle_wrench = ankleWrench(w.left_foot_body, w.left_sensor_frame, truth_.left_contact_wrench_W,
                                           X_W_lsole.translation(), w.previous_left_foot_velocity_W);
  sensors_.right_ankle_wrench = ankleWrench(w.right_foot_body, w.right_sensor_frame, truth_.right_contact_wrench_W,
                                            X_W_rsole.translation(), w.previous_right_foot_velocity_W);

  // IMU on the root body: orientation, angular velocity and proper acceleration in its frame.
  const Eigen::Isometry3d X_W_imu = X_W_root * sim_model_.frames[w.imu_frame].X_body_frame;
  const Eigen::Vector3d imu_velocity_W = com_velocity_W + omega_W.cross(X_W_imu.translation() - base_com_W);
  const Eigen::Vector3d accel_W = w.has_previous_velocity ? Eigen::Vector3d((imu_velocity_W - w.previous_imu_velocity_W) / dt_)
                                                          : Eigen::Vector3d::Zero();
  w.previous_imu_velocity_W = imu_velocity_W;
  w.has_previous_velocity = true;
  const Eigen::Matrix3d R_imu_W = X_W_imu.linear().transpose();
  sensors_.imu_angular_velocity = R_imu_W * omega_W;
  sensors_.imu_linear_acceleration = R_imu_W * (accel_W + Eigen::Vector3d(0, 0, kGravity_mps2));
  Eigen::Quaterniond orientation(X_W_imu.linear());
  for (int i = 0; i < 3; ++i) {
    sensors_.imu_angular_velocity[i] += noisy(noise_.gyro_noise_rad_s);
    sensors_.imu_linear_acceleration[i] += noisy(noise_.accelerometer_noise_m_s2);
  }
  if (noise_.imu_orientation_noise_rad > 0.0) {
    const Eigen::Vector3d e(noisy(noise_.imu_orientation_noise_rad), noisy(noise_.imu_orientation_noise_rad),
                            noisy(noise_.imu_orientation_noise_rad));
    orientation = Eigen::Quaterniond(Eigen::AngleAxisd(e.norm(), e.norm() > 0 ? Eigen::Vector3d(e.normalized()) : Eigen::Vector3d::UnitZ())) * orientation;
  }
  sensors_.imu_orientation_W = orientation;
  sensors_.time_s = time_s_;
}

// The realistic plant's sensors. The ankle sensor sits above the bush, on the ankle link: it reads
// the wrench that crosses it, the ground's wrench on the foot minus the foot's inertial force, in
// the ankle link's frame (where the controller's model puts it). The foot's acceleration is the
// second difference of its CoM position, which Bullet integrates exactly from the step's
// velocities. Raw readings pass the F/T and accelerometer low-passes (continuous-time cut-offs),
// then get bias and white noise (drawn per reading time, gaussianAt), then wait sensor_latency_s
// in a ring of physics steps.
void BulletWorld::refreshRealisticSensors() {
  Impl& w = *impl_;
  SensorReadings& r = w.fresh;

  for (int j = 0; j < sim_model_.numJoints(); ++j) {
    r.joint_positions_rad[j] = w.body->getJointPos(w.joint_link[j]);
    r.joint_velocities_rad_s[j] = w.body->getJointVel(w.joint_link[j]);
  }

  auto ankleWrench = [&](int foot_body, int sensor_frame, int sole_frame, const Vector6d& contact_W,
                         Eigen::Vector3d& previous_com_W) {
    const Eigen::Isometry3d X_W_foot = bodyPose(foot_body);
    const Eigen::Vector3d com_W = X_W_foot * sim_model_.bodies[foot_body].com_B;
    const Eigen::Vector3d previous_velocity = w.has_previous_velocity
                                                  ? (foot_body == w.left_foot_body ? w.previous_left_foot_velocity_W
                                                                                   : w.previous_right_foot_velocity_W)
                                                  : Eigen::Vector3d::Zero();
    const Eigen::Vector3d velocity = w.has_previous_velocity ? Eigen::Vector3d((com_W - previous_com_W) / dt_)
                                                             : Eigen::Vector3d::Zero();
    const Eigen::Vector3d accel = w.has_previous_velocity ? Eigen::Vector3d((velocity - previous_velocity) / dt_)
                                                          : Eigen::Vector3d::Zero();
    previous_com_W = com_W;
    (foot_body == w.left_foot_body ? w.previous_left_foot_velocity_W : w.previous_right_foot_velocity_W) = velocity;
    const auto& foot = sim_model_.bodies[foot_body];
    const Eigen::Isometry3d X_W_sensor = bodyPose(foot.parent) * foot.X_parent_body *
                                         sim_model_.frames[sensor_frame].X_body_frame;
    const Eigen::Vector3d s = X_W_sensor.translation();
    const Eigen::Vector3d sole_W = (X_W_foot * sim_model_.frames[sole_frame].X_body_frame).translation();
    const double mass = foot.mass_kg;
    const Eigen::Vector3d force_W = contact_W.tail<3>() - mass * accel;
    const Eigen::Vector3d torque_W = contact_W.head<3>() + (sole_W - s).cross(contact_W.tail<3>()) -
                                     (com_W - s).cross(mass * accel);
    Vector6d wrench;
    wrench.head<3>() = X_W_sensor.linear().transpose() * torque_W;
    wrench.tail<3>() = X_W_sensor.linear().transpose() * force_W;
    return wrench;
  };
  r.left_ankle_wrench = ankleWrench(w.left_foot_body, w.left_sensor_frame, w.left_sole_frame,
                                     truth_.left_contact_wrench_W, w.previous_left_foot_com_W);
  r.right_ankle_wrench = ankleWrench(w.right_foot_body, w.right_sensor_frame, w.right_sole_frame,
                                      truth_.right_contact_wrench_W, w.previous_right_foot_com_W);

  const Eigen::Isometry3d X_W_root = bodyPose(0);
  const Eigen::Vector3d omega_W = toEigen(w.body->getBaseOmega());
  const Eigen::Vector3d com_velocity_W = toEigen(w.body->getBaseVel());
  const Eigen::Vector3d base_com_W = toEigen(w.body->getBaseWorldTransform().getOrigin());
  const Eigen::Isometry3d X_W_imu = X_W_root * sim_model_.frames[w.imu_frame].X_body_frame;
  const Eigen::Vector3d imu_velocity_W = com_velocity_W + omega_W.cross(X_W_imu.translation() - base_com_W);
  const Eigen::Vector3d accel_W = w.has_previous_velocity
                                      ? Eigen::Vector3d((imu_velocity_W - w.previous_imu_velocity_W) / dt_)
                                      : Eigen::Vector3d::Zero();
  w.previous_imu_velocity_W = imu_velocity_W;
  w.has_previous_velocity = true;
  const Eigen::Matrix3d R_imu_W = X_W_imu.linear().transpose();
  r.imu_linear_acceleration = R_imu_W * (accel_W + Eigen::Vector3d(0, 0, kGravity_mps2));
  r.imu_angular_velocity = R_imu_W * omega_W;
  r.imu_orientation_W = Eigen::Quaterniond(X_W_imu.linear());
  sensors_ = w.sensor_chain.update(r, time_s_, noise_);
}

}  // namespace stairlab
