// HRP-4 in Bullet: our kinematics against Bullet's, standing on flat ground and across a step,
// and the ankle force sensors against the contact manifolds (the ground truth).
#include <random>

#include <gtest/gtest.h>

#include "runner/sim/BulletWorld.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/sim/Stand.h"
#include "runner/experiment/YamlConfig.h"
#include "stabilizer/StancePosture.h"
#include "stabilizer/WholeBodyIk.h"

namespace stairlab {
namespace {

SceneConfig scene(const std::string& name) {
  const std::string path = std::string(STAIRLAB_SOURCE_DIR) + "/assets/scenes/" + name;
  SceneConfig s;
  readYaml(loadYamlFile(path), s, path, "scene");
  return s;
}

// The ideal plant (rigid feet, noiseless sensors): the sensor-against-truth and momentum checks
// below are about it; the realistic plant's sensor chain has its own tests.
PlantConfig idealPlant() {
  PlantConfig p;
  p.model = PlantModel::kIdeal;
  return p;
}

// Bullet integrates and stores link frames at their CoMs on principal axes; converting back to
// URDF link frames through our model must give our forward kinematics to round-off (1e-9).
TEST(BulletWorld, ForwardKinematicsEqualsBulletLinkTransforms) {
  BulletWorld world(defaultUrdfPath(), scene("flat.yaml"));
  const RobotModel& model = world.simModel();
  KinematicsData data(model);
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    Configuration q(model);
    q.base_position_W = Eigen::Vector3d(u(rng), u(rng), 1.0 + 0.2 * u(rng));
    q.base_orientation_W = Eigen::Quaterniond(1.0, 0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)).normalized();
    for (int j = 0; j < model.numJoints(); ++j) {
      const auto& joint = model.joints[j];
      q.joints_rad[j] = joint.lower_rad + 0.5 * (u(rng) + 1.0) * (joint.upper_rad - joint.lower_rad);
    }
    world.setConfiguration(q);
    forwardKinematics(model, q, data);
    for (size_t b = 0; b < model.bodies.size(); ++b)
      worst = std::max(worst, (world.bodyPose(static_cast<int>(b)).matrix() - data.X_W_body[b].matrix()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-9);
}

class Standing : public ::testing::Test {
 protected:
  RobotModel model = loadRobotModel(defaultUrdfPath());
  Eigen::VectorXd half_sitting = loadHalfSitting(model, defaultHalfSittingPath());
};

TEST_F(Standing, TenSecondsOnFlatGround) {
  BulletWorld world(defaultUrdfPath(), scene("flat.yaml"), {}, {}, {}, idealPlant());
  const StandResult r = runStand(world, halfSittingOnGround(model, half_sitting), 10.0);
  EXPECT_LT(r.base_drift_m, 0.005);
  EXPECT_LT(r.base_tilt_rad, 0.01);
  EXPECT_LT(std::abs(r.force_ratio - 1.0), 0.01);
  // CoPs inside the soles (half-length 0.112 m, half-width 0.065 m).
  for (const Eigen::Vector2d& cop : {r.cop_left_m, r.cop_right_m}) {
    EXPECT_LT(std::abs(cop.x()), 0.112);
    EXPECT_LT(std::abs(cop.y()), 0.065);
  }
  EXPECT_TRUE(r.non_foot_contact.empty()) << r.non_foot_contact;
  // Ankle sensors against the manifolds: the bounds, 1 N and 2 mm.
  EXPECT_LT(r.sensor_force_error_max_n, 1.0);
  EXPECT_LT(r.sensor_cop_error_max_m, 0.002);
}

TEST_F(Standing, OneFootOnTheFirstStepFiveSecondsWithoutSlipping) {
  const SceneConfig stairs = scene("airbus-staircase.yaml");
  BulletWorld world(defaultUrdfPath(), stairs, {}, {}, {}, idealPlant());
  Configuration q = halfSittingOnGround(model, half_sitting);
  // Right sole on the ground behind the first riser, left sole centred on the first tread.
  const double riser = stairs.first_riser_x_m;
  Eigen::Isometry3d left = Eigen::Isometry3d::Identity(), right = Eigen::Isometry3d::Identity();
  left.translation() = Eigen::Vector3d(riser + 0.5 * stairs.step_length_m, 0.09, stairs.step_height_m);
  right.translation() = Eigen::Vector3d(riser - 0.12, -0.09, 0.0);
  q.base_position_W.x() = 0.5 * (left.translation().x() + right.translation().x());
  q.base_position_W.z() += 0.5 * stairs.step_height_m;
  const StanceResult stance = solveStance(model, {{model.requireFrame("l_sole"), left}, {model.requireFrame("r_sole"), right}},
                                          0.5 * (left.translation() + right.translation()).head<2>(), q);
  ASSERT_TRUE(stance.converged) << "residual " << stance.residual;
  const StandResult r = runStand(world, q, 5.0);
  EXPECT_LT(r.foot_slip_max_m, 0.002);
  EXPECT_LT(r.base_tilt_rad, 0.02);
  EXPECT_LT(std::abs(r.force_ratio - 1.0), 0.01);
  EXPECT_TRUE(r.non_foot_contact.empty()) << r.non_foot_contact;
  EXPECT_LT(r.sensor_force_error_max_n, 1.0);
  EXPECT_LT(r.sensor_cop_error_max_m, 0.002);
}

// The ground truth itself is physical: the contact forces read from the manifolds equal the rate
// of change of the robot's linear momentum minus its weight while the arms swing to load the feet
// dynamically. The rate is taken as Bullet's semi-implicit step makes it, at the step's start
// configuration q_k: m (J_com(q_k) (v_k+1 - v_k) / dt + Jdot_com(q_k, v_k) v_k). Measured worst
// 0.11 N; bound 0.5 N (0.13 % of the weight: what 10 solver iterations leave between the contact
// impulses and the velocities they produce).
TEST_F(Standing, ContactManifoldsEqualTheRateOfLinearMomentum) {
  BulletWorld world(defaultUrdfPath(), scene("flat.yaml"), {}, {}, {}, idealPlant());
  const Configuration q0 = halfSittingOnGround(model, half_sitting);
  world.reset(q0);
  const RobotModel& sim = world.simModel();
  KinematicsData data(sim);
  VelocityKinematicsData vel(sim);
  Eigen::MatrixXd J(3, sim.numVelocities());
  Eigen::VectorXd v(sim.numVelocities()), v_next(sim.numVelocities());
  Configuration q(sim);
  auto velocity = [&](Eigen::VectorXd& out) {
    const GroundTruth& t = world.truth();
    out << t.base_angular_velocity_W, t.base_velocity_W, world.sensors().joint_velocities_rad_s;
  };
  Eigen::VectorXd targets = q0.joints_rad;
  const int shoulder_l = sim.jointIndex("L_SHOULDER_P"), shoulder_r = sim.jointIndex("R_SHOULDER_P");
  double worst = 0.0;
  for (int k = 1; k <= 2000; ++k) {
    world.readConfiguration(q);
    velocity(v);
    forwardKinematics(sim, q, data);
    comJacobian(sim, data, J);
    velocityKinematics(sim, data, v, vel);
    const Eigen::Vector3d bias = comAccelerationBias(sim, data, vel);
    const double t = k * world.physicsStep();
    targets[shoulder_l] = q0.joints_rad[shoulder_l] - 0.6 * std::sin(2.0 * M_PI * t);
    targets[shoulder_r] = q0.joints_rad[shoulder_r] + 0.6 * std::sin(2.0 * M_PI * t);
    world.setJointTargets(targets);
    world.step();
    velocity(v_next);
    const Eigen::Vector3d momentum_rate = sim.mass_kg * (J * (v_next - v) / world.physicsStep() + bias);
    const Eigen::Vector3d contact = world.truth().left_contact_wrench_W.tail<3>() + world.truth().right_contact_wrench_W.tail<3>();
    if (k > 10) worst = std::max(worst, (contact - (momentum_rate + Eigen::Vector3d(0, 0, sim.mass_kg * 9.81))).norm());
  }
  EXPECT_LT(worst, 0.5);
}

// The ideal plant's sensor noise is seeded: same seed, same readings; it is off by default.
TEST_F(Standing, SensorNoiseIsSeededAndOffByDefault) {
  SensorNoiseConfig noise;
  noise.force_noise_n = 1.0;
  noise.encoder_noise_rad = 1e-3;
  noise.noise_seed = 5;
  BulletWorld a(defaultUrdfPath(), scene("flat.yaml"), noise, {}, {}, idealPlant());
  BulletWorld b(defaultUrdfPath(), scene("flat.yaml"), noise, {}, {}, idealPlant());
  BulletWorld clean(defaultUrdfPath(), scene("flat.yaml"), {}, {}, {}, idealPlant());
  const Configuration q = halfSittingOnGround(model, half_sitting);
  for (BulletWorld* w : {&a, &b, &clean}) {
    w->reset(q);
    for (int i = 0; i < 50; ++i) w->step();
  }
  EXPECT_EQ(a.sensors().left_ankle_wrench, b.sensors().left_ankle_wrench);
  EXPECT_EQ(a.sensors().joint_positions_rad, b.sensors().joint_positions_rad);
  EXPECT_GT((a.sensors().left_ankle_wrench - clean.sensors().left_ankle_wrench).norm(), 0.1);
  EXPECT_LT((clean.sensors().joint_positions_rad - clean.configuration().joints_rad).norm(), 1e-15);
}

}  // namespace
}  // namespace stairlab
