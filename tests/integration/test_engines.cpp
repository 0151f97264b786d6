// The engine-neutral claims, checked on both engines (scene.engine: bullet, mujoco): the standing
// robot's force balance, the ankle sensors against the contact truth, the engine's forward
// kinematics, mass and CoM against the controller's model, the paper staircase climbed with the
// paper's tuning, the shared parts of SimWorldBase (ideal sensor noise, scene geometry) giving the
// same in both; and a sweep over scene.engine storing both in one database.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/sim/ClosedLoop.h"
#include "runner/sim/IdealSensors.h"
#include "runner/sim/MujocoWorld.h"
#include "runner/sim/SceneGeometry.h"
#include "runner/config/ServoModel.h"
#include "runner/sim/SimWorld.h"
#include "runner/sim/Stand.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/sweep/SweepCommand.h"
#include "stabilizer/Kinematics.h"
#include "tests/integration/EngineScenes.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

class Engines : public testing::TestWithParam<std::string> {};

// Standing 2 s at half-sitting, the mean vertical force over the second second carries the
// robot's weight: within 1 % from the contacts (truth) and from the ankle sensors.
TEST_P(Engines, StandingForceBalanceWithinOnePercent) {
  const std::unique_ptr<SimWorld> world = makeSimWorld(defaultUrdfPath(), flatScene(GetParam()));
  const RobotModel model = loadRobotModel(defaultUrdfPath());
  const StandResult r = runStand(*world, halfSittingOnGround(model, loadHalfSitting(model, defaultHalfSittingPath())), 2.0);
  EXPECT_NEAR(r.truth_force_ratio, 1.0, 0.01);
  EXPECT_NEAR(r.force_ratio, 1.0, 0.01);
  EXPECT_TRUE(r.non_foot_contact.empty()) << r.non_foot_contact;
  EXPECT_LT(r.base_drift_m, 0.005);
}

// The ankle sensors' force and CoP, moved to the sole, equal the contact truth once settled: the
// sign convention (ground on foot) and the foot's weight removal are the same in both engines.
// Tolerances: 0.5 N (a foot's inertial force while settling) and 1 mm of CoP. The ideal plant:
// the realistic one adds noise, biases, a low-pass and latency on purpose.
TEST_P(Engines, AnkleSensorsAgreeWithContactTruth) {
  PlantConfig ideal;
  ideal.model = PlantModel::kIdeal;
  const std::unique_ptr<SimWorld> world = makeSimWorld(defaultUrdfPath(), flatScene(GetParam()), {}, {}, {}, ideal);
  const RobotModel model = loadRobotModel(defaultUrdfPath());
  const StandResult r = runStand(*world, halfSittingOnGround(model, loadHalfSitting(model, defaultHalfSittingPath())), 2.0);
  EXPECT_LT(r.sensor_force_error_max_n, 0.5);
  EXPECT_LT(r.sensor_cop_error_max_m, 1e-3);
  // Both feet carry weight at half-sitting, the CoP under the ankle (sole frame x within 3 cm).
  EXPECT_GT(world->sensors().left_ankle_wrench[5], 100.0);
  EXPECT_GT(world->sensors().right_ankle_wrench[5], 100.0);
  EXPECT_LT(r.cop_left_m.norm(), 0.03);
  EXPECT_LT(r.cop_right_m.norm(), 0.03);
}

// Random configurations (seeded): every body pose the engine computes equals the controller's
// kinematics on the simulated model to 1e-9 m and 1e-9 rad; the engine's mass and CoM equal the
// model's.
TEST_P(Engines, ForwardKinematicsMassAndComEqualTheModel) {
  const std::unique_ptr<SimWorld> world = makeSimWorld(defaultUrdfPath(), flatScene(GetParam()));
  const RobotModel& model = world->simModel();
  KinematicsData data(model);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    Configuration q(model);
    q.base_position_W = Eigen::Vector3d(unit(rng), unit(rng), 1.0 + unit(rng));
    q.base_orientation_W = Eigen::Quaterniond(unit(rng), unit(rng), unit(rng), unit(rng)).normalized();
    for (int j = 0; j < model.numJoints(); ++j) {
      const auto& joint = model.joints[j];
      q.joints_rad[j] = joint.lower_rad + 0.5 * (1.0 + unit(rng)) * (joint.upper_rad - joint.lower_rad);
    }
    world->setConfiguration(q);
    forwardKinematics(model, q, data);
    for (int b = 0; b < static_cast<int>(model.bodies.size()); ++b) {
      const Eigen::Isometry3d X = world->bodyPose(b);
      EXPECT_LT((X.translation() - data.X_W_body[b].translation()).norm(), 1e-9) << model.bodies[b].name;
      EXPECT_LT(Eigen::AngleAxisd(X.linear().transpose() * data.X_W_body[b].linear()).angle(), 1e-9)
          << model.bodies[b].name;
    }
    EXPECT_LT((world->engineCom_W() - data.com_total_W).norm(), 1e-9);
    const Configuration back = world->configuration();
    EXPECT_LT((back.joints_rad - q.joints_rad).norm(), 1e-12);
    EXPECT_LT((back.base_position_W - q.base_position_W).norm(), 1e-12);
  }
  EXPECT_NEAR(world->engineMass_kg(), model.mass_kg, 1e-9);
  EXPECT_NEAR(world->engineMass_kg(), loadRobotModel(defaultUrdfPath()).mass_kg, 1e-9);
}

// The paper's staircase with the paper's tuning, full body: climbed, every step, in either engine.
TEST_P(Engines, PaperStaircaseClimbedWithThePapersTuning) {
  ExperimentConfig experiment = loadExperiment(std::string(STAIRLAB_SOURCE_DIR) + "/experiments/paper-airbus-staircase.yaml",
                                               {"scene.engine=" + GetParam()});
  const ClosedLoopMetrics m = runClosedLoop(closedLoopSetup(experiment));
  EXPECT_FALSE(m.fell) << m.fall_reason;
  EXPECT_EQ(m.steps_completed, m.steps_planned);
  EXPECT_EQ(m.feet_on_final_contacts, 1);
  EXPECT_LT(m.dcm_error_rms_m, 0.03);
}

// The realistic plant stands in either engine: the weight is carried (1 %), and each ankle bush,
// deflected by the foot's load, holds it with its spring: torque −K θ within 5 % at rest.
TEST_P(Engines, RealisticPlantStandsOnItsAnkleBushes) {
  PlantConfig plant;
  plant.model = PlantModel::kRealistic;
  const std::unique_ptr<SimWorld> world = makeSimWorld(defaultUrdfPath(), flatScene(GetParam()), {}, {}, {}, plant);
  const RobotModel model = loadRobotModel(defaultUrdfPath());
  const StandResult r = runStand(*world, halfSittingOnGround(model, loadHalfSitting(model, defaultHalfSittingPath())), 2.0);
  EXPECT_NEAR(r.truth_force_ratio, 1.0, 0.01);
  EXPECT_TRUE(r.non_foot_contact.empty()) << r.non_foot_contact;
  const Eigen::Vector3d K(plant.ankle.ankle_roll_stiffness_nm_rad, plant.ankle.ankle_pitch_stiffness_nm_rad,
                          plant.ankle.ankle_yaw_stiffness_nm_rad);
  for (bool left : {true, false}) {
    const Eigen::Vector3d theta = world->ankleDeflection(left);
    EXPECT_GT(theta.norm(), 1e-5);
    EXPECT_LT((world->ankleBushTorque(left) + K.cwiseProduct(theta)).norm(), 0.05 * K.cwiseProduct(theta).norm() + 1e-3);
  }
}

// Issue 21: the implicit bushes are bounded by the robot, not the step. Ten times stiffer
// (20 000 N m/rad roll and pitch, 10 000 yaw: ω dt = 4.6 on the free foot at 400 Hz, the explicit
// law's bound is 2), at 400 Hz, the robot stands and each bush holds it with its spring, −K θ
// within 5 %. With the explicit law the same stand does not hold (diverges or tips), so this test
// fails with it. 400 Hz, not 200: MuJoCo's servo spring is explicit (K = 8200 N m/rad at the ankle
// pitch) and its contacts need two steps of their 5 ms time constant. MuJoCo only: Bullet's
// implicit rows stay bounded but do not hold the static law there (test_realistic_plant).
TEST_P(Engines, StiffAnkleBushesHoldAtFourHundredHertz) {
  if (GetParam() == "bullet") GTEST_SKIP() << "Bullet keeps the explicit bush by default (runner/sim/README.md)";
  SceneConfig scene = flatScene(GetParam());
  scene.physics_rate_hz = 400.0;
  const RobotModel model = loadRobotModel(defaultUrdfPath());
  const Configuration q0 = halfSittingOnGround(model, loadHalfSitting(model, defaultHalfSittingPath()));
  auto stand = [&](AnkleIntegration integration, bool& bush_law_holds) {
    PlantConfig plant = realisticPlant();
    plant.ankle.ankle_integration = integration;
    plant.ankle.ankle_roll_stiffness_nm_rad = plant.ankle.ankle_pitch_stiffness_nm_rad = 20000.0;
    plant.ankle.ankle_yaw_stiffness_nm_rad = 10000.0;
    const std::unique_ptr<SimWorld> world = makeSimWorld(defaultUrdfPath(), scene, {}, {}, {}, plant);
    const StandResult r = runStand(*world, q0, 2.0);
    const Eigen::Vector3d K(plant.ankle.ankle_roll_stiffness_nm_rad, plant.ankle.ankle_pitch_stiffness_nm_rad,
                            plant.ankle.ankle_yaw_stiffness_nm_rad);
    bush_law_holds = true;
    for (bool left : {true, false}) {
      const Eigen::Vector3d theta = world->ankleDeflection(left);
      const double error = (world->ankleBushTorque(left) + K.cwiseProduct(theta)).norm();
      bush_law_holds = bush_law_holds && theta.norm() > 1e-6 && error < 0.05 * K.cwiseProduct(theta).norm() + 1e-3;
    }
    return r;
  };
  bool implicit_law = false, explicit_law = false;
  const StandResult r = stand(AnkleIntegration::kImplicit, implicit_law);
  EXPECT_NEAR(r.truth_force_ratio, 1.0, 0.01);
  EXPECT_TRUE(r.non_foot_contact.empty()) << r.non_foot_contact;
  EXPECT_LT(r.base_tilt_rad, 0.05);  // upright (MuJoCo's pyramidal contacts let it slide a few cm at 400 Hz)
  EXPECT_TRUE(implicit_law);
  const StandResult e = stand(AnkleIntegration::kExplicit, explicit_law);
  EXPECT_FALSE(std::abs(e.truth_force_ratio - 1.0) < 0.01 && e.base_tilt_rad < 0.05 && explicit_law)
      << "explicit: force ratio " << e.truth_force_ratio << ", tilt " << e.base_tilt_rad << " rad";
}

// The realistic plant's torque-level PD servo (ServoModel.h) is the same law in either engine:
// standing 1.5 s, each leg joint's applied torque is K (q* − q) − D q̇ with the shared gains, within
// 5 % (Bullet's soft motor row is solved by 10 Gauss-Seidel iterations; MuJoCo's spring plus its
// implicit joint damping is exact up to the step's integration).
TEST_P(Engines, RealisticPdServoAppliesItsLaw) {
  PlantConfig plant;
  plant.model = PlantModel::kRealistic;
  plant.servo.command_latency_s = 0.0;
  plant.sensors.ft_force_noise_n = plant.sensors.ft_torque_noise_nm = 0.0;
  plant.sensors.gyro_white_noise_rad_s = plant.sensors.accel_white_noise_m_s2 = 0.0;
  const std::unique_ptr<SimWorld> world = makeSimWorld(defaultUrdfPath(), flatScene(GetParam()), {}, {}, {}, plant);
  const RobotModel model = loadRobotModel(defaultUrdfPath());
  const Configuration q0 = halfSittingOnGround(model, loadHalfSitting(model, defaultHalfSittingPath()));
  world->reset(q0);
  for (int k = 0; k < 1500; ++k) {
    world->setJointTargets(q0.joints_rad);
    world->step();
  }
  const RobotModel& sim = world->simModel();
  for (const char* name : {"L_KNEE_P", "R_KNEE_P", "L_HIP_P", "R_HIP_P", "L_ANKLE_P", "R_ANKLE_P"}) {
    const int j = sim.jointIndex(name);
    const PdServoGains g = pdServoGains(plant.servo, sim.joints[j].effort_limit_nm);
    const double q = world->sensors().joint_positions_rad[j], v = world->sensors().joint_velocities_rad_s[j];
    const double expected = g.stiffness_nm_rad * (q0.joints_rad[j] - q) - g.damping_nms_rad * v;
    const double applied = world->truth().joint_torques_nm[j];
    EXPECT_GT(std::abs(applied), 1.0) << name;  // the legs carry the robot's weight
    EXPECT_NEAR(applied, expected, 0.05 * std::abs(expected) + 0.05) << name;
  }
}

// Same experiment, same numbers: two realistic-plant runs (noise, latency, bushes) of 1 s give
// bit-identical metrics in either engine.
TEST_P(Engines, SameExperimentGivesBitIdenticalMetrics) {
  const ExperimentConfig experiment =
      loadExperiment(std::string(STAIRLAB_SOURCE_DIR) + "/experiments/paper-fig4-com-admittance.yaml",
                     {"scene.engine=" + GetParam(), "simulation.plant.model=realistic", "simulation.duration_s=1"});
  const ClosedLoopMetrics a = runClosedLoop(closedLoopSetup(experiment));
  const ClosedLoopMetrics b = runClosedLoop(closedLoopSetup(experiment));
  EXPECT_EQ(a.dcm_error_rms_m, b.dcm_error_rms_m);
  EXPECT_EQ(a.zmp_error_rms_m, b.zmp_error_rms_m);
  EXPECT_EQ(a.max_knee_torque_nm, b.max_knee_torque_nm);
  EXPECT_EQ(a.foot_slip_max_m, b.foot_slip_max_m);
}

// The ideal plant's sensor noise is IdealSensors.h's in either engine, drawn in its order from the
// seed: a world with every simulation.*_noise_* channel on and one without, driven alike (without a
// controller the noise never reaches the physics), differ by exactly what addIdealSensorNoise
// draws from a generator of the same seed, one reading per refresh (construction, reset, each
// step). Compared after each step (MuJoCo's ideal accelerometer reads gravity without noise at
// time 0). Tolerance 1e-9: the rounding of (x + n) − x, against noise of 1e-3 and more.
TEST_P(Engines, IdealSensorNoiseIsTheSharedSequence) {
  PlantConfig ideal;
  ideal.model = PlantModel::kIdeal;
  SensorNoiseConfig noise;
  noise.encoder_noise_rad = 0.001;
  noise.force_noise_n = 2.0;
  noise.torque_noise_nm = 0.1;
  noise.gyro_noise_rad_s = 0.01;
  noise.accelerometer_noise_m_s2 = 0.05;
  noise.imu_orientation_noise_rad = 0.005;
  noise.noise_seed = 11;
  const std::unique_ptr<SimWorld> noisy = makeSimWorld(defaultUrdfPath(), flatScene(GetParam()), noise, {}, {}, ideal);
  const std::unique_ptr<SimWorld> clean = makeSimWorld(defaultUrdfPath(), flatScene(GetParam()), {}, {}, {}, ideal);
  const RobotModel model = loadRobotModel(defaultUrdfPath());
  const Configuration q0 = halfSittingOnGround(model, loadHalfSitting(model, defaultHalfSittingPath()));

  std::mt19937 rng(noise.noise_seed);
  SensorReadings expected;  // the noise alone: added to a zero reading
  auto drawReading = [&] {
    expected = SensorReadings{};
    expected.joint_positions_rad = Eigen::VectorXd::Zero(model.numJoints());
    expected.joint_velocities_rad_s = Eigen::VectorXd::Zero(model.numJoints());
    addIdealSensorNoise(noise, rng, expected);
  };
  drawReading();  // the constructor's reset
  noisy->reset(q0);
  clean->reset(q0);
  drawReading();
  constexpr double kTolerance = 1e-9;
  for (int k = 0; k < 5; ++k) {
    for (SimWorld* world : {noisy.get(), clean.get()}) {
      world->setJointTargets(q0.joints_rad);
      world->step();
    }
    drawReading();
    const SensorReadings& a = noisy->sensors();
    const SensorReadings& b = clean->sensors();
    ASSERT_GT(expected.joint_positions_rad.cwiseAbs().minCoeff(), 0.0);
    EXPECT_LT((a.joint_positions_rad - b.joint_positions_rad - expected.joint_positions_rad).cwiseAbs().maxCoeff(), kTolerance);
    EXPECT_EQ(a.joint_velocities_rad_s, b.joint_velocities_rad_s);
    EXPECT_LT((a.left_ankle_wrench - b.left_ankle_wrench - expected.left_ankle_wrench).cwiseAbs().maxCoeff(), kTolerance);
    EXPECT_LT((a.right_ankle_wrench - b.right_ankle_wrench - expected.right_ankle_wrench).cwiseAbs().maxCoeff(), kTolerance);
    EXPECT_LT((a.imu_angular_velocity - b.imu_angular_velocity - expected.imu_angular_velocity).cwiseAbs().maxCoeff(), kTolerance);
    EXPECT_LT((a.imu_linear_acceleration - b.imu_linear_acceleration - expected.imu_linear_acceleration).cwiseAbs().maxCoeff(),
              kTolerance);
    EXPECT_LT((a.imu_orientation_W * b.imu_orientation_W.inverse()).angularDistance(expected.imu_orientation_W), kTolerance);
    EXPECT_EQ(a.time_s, b.time_s);
  }
}

// Both engines build their world from the shared scene boxes: the robot set down at half-sitting
// on the paper staircase's landing (SceneGeometry.h, at treadHeight) stands there, its weight on
// its soles within 1 %, its root link within 5 mm of where it was put.
TEST_P(Engines, StandsOnTheLandingOfTheSharedStaircase) {
  SceneConfig scene;
  scene.engine = GetParam();
  const std::unique_ptr<SimWorld> world = makeSimWorld(defaultUrdfPath(), scene);
  const RobotModel model = loadRobotModel(defaultUrdfPath());
  Configuration q = halfSittingOnGround(model, loadHalfSitting(model, defaultHalfSittingPath()),
                                        riserX(scene, scene.num_steps) + 0.5 * scene.landing_length_m);
  q.base_position_W.z() += treadHeight(scene, scene.num_steps);
  const StandResult r = runStand(*world, q, 1.0);
  EXPECT_NEAR(r.truth_force_ratio, 1.0, 0.01);
  EXPECT_TRUE(r.non_foot_contact.empty()) << r.non_foot_contact;
  EXPECT_LT(r.base_drift_m, 0.005);
}

INSTANTIATE_TEST_SUITE_P(BothEngines, Engines, testing::Values("bullet", "mujoco"),
                         [](const testing::TestParamInfo<std::string>& info) { return info.param; });

// The generated MJCF holds the robot as the issue asks: a free root joint, one position servo per
// joint bounded by its URDF effort, force/torque sensors on the ankle sensor sites, an IMU site.
TEST(MujocoWorld, GeneratedModelHasFreeRootServosAndSensorSites) {
  const MujocoWorld world(defaultUrdfPath(), SceneConfig{});
  const std::string& xml = world.mjcf();
  EXPECT_NE(xml.find("<freejoint name=\"root\"/>"), std::string::npos);
  const RobotModel& model = world.simModel();
  for (const auto& joint : model.joints)
    EXPECT_NE(xml.find("<position name=\"" + joint.name + "\""), std::string::npos) << joint.name;
  EXPECT_NE(xml.find("forcerange=\"-242.76 242.76\""), std::string::npos);
  for (const char* site : {"LeftFootForceSensor", "RightFootForceSensor", "imu"})
    EXPECT_NE(xml.find(std::string("<site name=\"") + site + "\""), std::string::npos) << site;
  // One ground box and one box per step of the paper's staircase.
  size_t boxes = 0;
  for (size_t at = 0; (at = xml.find("contype=\"0\" conaffinity=\"1\"", at)) != std::string::npos; ++at) ++boxes;
  EXPECT_EQ(boxes, 1u + static_cast<size_t>(SceneConfig{}.num_steps));
}

// MuJoCo skips its broad phase (option collision "predefined"), so every pair that may touch is
// listed: each scene box with each robot collider, none twice; a box or collider left out of the
// list would let the robot pass through it.
TEST(MujocoWorld, ContactPairsListEveryBoxWithEveryCollider) {
  const SceneConfig scene;
  const MujocoWorld world(defaultUrdfPath(), scene);
  const std::string& xml = world.mjcf();
  EXPECT_NE(xml.find("collision=\"predefined\""), std::string::npos);
  const size_t num_boxes = sceneBoxes(scene).size();
  const size_t num_colliders = world.simModel().collisions.size();
  ASSERT_GT(num_colliders, 0u);
  std::set<std::string> pairs;
  size_t count = 0;
  for (size_t at = 0; (at = xml.find("<pair geom1=\"", at)) != std::string::npos; ++at, ++count) {
    const size_t end = xml.find("\" condim", at);
    pairs.insert(xml.substr(at, end - at));
  }
  EXPECT_EQ(count, num_boxes * num_colliders);
  EXPECT_EQ(pairs.size(), count);
  for (size_t k = 0; k < num_boxes; ++k)
    for (size_t c = 0; c < num_colliders; ++c)
      EXPECT_EQ(pairs.count("<pair geom1=\"scene_box_" + std::to_string(k) + "\" geom2=\"collider_" + std::to_string(c)), 1u)
          << k << " " << c;
}

// The scene's boxes are the staircase the plan and the metrics assume (stabilizer/FootstepPlan.h):
// across the stairs and beyond, the top of the highest box under x is surfaceHeightAt(x); a zero
// rise leaves the ground slab alone; the MJCF holds each box at its size and centre.
TEST(SceneGeometry, BoxesAreTheStaircaseOfThePlan) {
  const SceneConfig scene;
  const std::vector<SceneBox> boxes = sceneBoxes(scene);
  ASSERT_EQ(boxes.size(), 1u + static_cast<size_t>(scene.num_steps));
  EXPECT_DOUBLE_EQ(boxes[0].centre_W.z() + boxes[0].half_extents_m.z(), 0.0);
  for (double x = -1.0; x < 3.0; x += 0.013) {
    double top = -1.0;
    for (const SceneBox& b : boxes)
      if (std::abs(x - b.centre_W.x()) < b.half_extents_m.x()) top = std::max(top, b.centre_W.z() + b.half_extents_m.z());
    EXPECT_NEAR(top, surfaceHeightAt(scene, x), 1e-12) << "x = " << x;
  }
  for (int k = 1; k <= scene.num_steps; ++k) {
    EXPECT_NEAR(boxes[k].centre_W.x() - boxes[k].half_extents_m.x(), riserX(scene, k), 1e-12) << k;
    EXPECT_NEAR(boxes[k].centre_W.z() - boxes[k].half_extents_m.z(), 0.0, 1e-12) << k;  // from the ground up
    EXPECT_DOUBLE_EQ(2.0 * boxes[k].half_extents_m.y(), scene.step_width_m);
  }
  SceneConfig flat = scene;
  flat.step_height_m = 0.0;
  EXPECT_EQ(sceneBoxes(flat).size(), 1u);

  const MujocoWorld world(defaultUrdfPath(), scene);
  auto text = [](const Eigen::Vector3d& v) {  // shortest round-trip text, as the MJCF writes numbers
    std::string out;
    for (int i = 0; i < 3; ++i) {
      char buffer[32];
      if (i > 0) out += ' ';
      out.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, v[i]).ptr);
    }
    return out;
  };
  for (const SceneBox& b : boxes) {
    const std::string geom = "size=\"" + text(b.half_extents_m) + "\" pos=\"" + text(b.centre_W) + "\"";
    EXPECT_NE(world.mjcf().find(geom), std::string::npos) << geom;
  }
}

// A push on the root moves the robot the same way in both engines' frame conventions: the CoM
// velocity it leaves is along the push, about its impulse over the mass (servos hold the posture).
TEST(MujocoWorld, PushOnTheRootMovesTheRobotAlongIt) {
  MujocoWorld world(defaultUrdfPath(), flatScene("mujoco"));
  const RobotModel model = loadRobotModel(defaultUrdfPath());
  world.reset(halfSittingOnGround(model, loadHalfSitting(model, defaultHalfSittingPath())));
  Push push;
  push.time_s = 0.5;
  push.duration_s = 0.05;
  push.force_y_n = 100.0;
  world.setPushes({push});
  EXPECT_THROW(world.setPushes({Push{0.0, 0.1, 1.0, 0.0, 0.0, "no_such_link"}}), std::invalid_argument);
  world.setPushes({push});
  const double y0 = world.engineCom_W().y();
  while (world.time() < 0.6) world.step();
  EXPECT_GT(world.engineCom_W().y() - y0, 0.002);
}

std::string stairlabBinary() { return (fs::read_symlink("/proc/self/exe").parent_path() / "stairlab").string(); }

// A sweep with the axis scene.engine=bullet,mujoco stores one run per engine, and the results
// view has an `engine` column telling them apart.
TEST(EngineSweep, StoresBothEnginesWithAnEngineColumn) {
  ASSERT_EQ(access(stairlabBinary().c_str(), X_OK), 0) << "build the stairlab target first";
  char pattern[] = "/tmp/stairlab-engines-test-XXXXXX";
  ASSERT_NE(mkdtemp(pattern), nullptr);
  const std::string dir = pattern;
  SweepOptions o;
  o.experiment_path = std::string(STAIRLAB_SOURCE_DIR) + "/experiments/paper-fig4-com-admittance.yaml";
  o.args = {"scene.engine=bullet,mujoco", "simulation.duration_s=0.5"};
  o.db_path = dir + "/engines.db";
  o.jobs = 1;
  o.executable = stairlabBinary();
  ASSERT_EQ(runSweepCommand(o), 0);
  ResultsDatabase db = ResultsDatabase::openReadOnly(o.db_path);
  const auto rows = db.query("SELECT engine, status, fell FROM results ORDER BY engine").rows;
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][0].text, "bullet");
  EXPECT_EQ(rows[1][0].text, "mujoco");
  for (const auto& row : rows) {
    EXPECT_EQ(row[1].text, "done");
    EXPECT_EQ(row[2].text, "0");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stairlab
