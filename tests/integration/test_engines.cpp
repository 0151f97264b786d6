// The engine-neutral claims, checked on both engines (scene.engine: bullet, mujoco): the standing
// robot's force balance, the ankle sensors against the contact truth, the engine's forward
// kinematics, mass and CoM against the controller's model, the paper staircase climbed with the
// paper's tuning; and a sweep over scene.engine storing both in one database.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/sim/ClosedLoop.h"
#include "runner/sim/MujocoWorld.h"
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
