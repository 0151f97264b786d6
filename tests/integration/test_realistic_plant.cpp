// The realistic plant (runner/sim: AnkleFlexibility, ServoModel, SensorModel) in Bullet: the ankle
// bushes' static law, the ZMP's first-order delay it gives a standing robot, the sensors' latency
// and seeded noise, and the ideal plant left as it was.
#include <cmath>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/AllocationCounter.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/experiment/ResolvedConfig.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/sim/BulletWorld.h"
#include "runner/sim/Stand.h"
#include "stabilizer/Pendulum.h"
#include "stabilizer/StancePosture.h"
#include "tests/integration/EngineScenes.h"

namespace stairlab {
namespace {

SceneConfig flatScene(double physics_rate_hz = 1000.0) {
  const std::string path = std::string(STAIRLAB_SOURCE_DIR) + "/assets/scenes/flat.yaml";
  SceneConfig s;
  readYaml(loadYamlFile(path), s, path, "scene");
  s.physics_rate_hz = physics_rate_hz;
  return s;
}

PlantConfig noiselessPlant() {
  PlantConfig p = realisticPlant();
  SensorModelConfig& s = p.sensors;
  s.ft_force_noise_n = s.ft_torque_noise_nm = s.ft_force_bias_n = s.ft_torque_bias_nm = 0.0;
  s.gyro_white_noise_rad_s = s.gyro_bias_rad_s = s.accel_white_noise_m_s2 = s.accel_bias_m_s2 = 0.0;
  return p;
}

class RealisticPlant : public ::testing::Test {
 protected:
  RobotModel model = loadRobotModel(defaultUrdfPath());
  Eigen::VectorXd half_sitting = loadHalfSitting(model, defaultHalfSittingPath());
  Configuration q0 = halfSittingOnGround(model, half_sitting);
};

// The bush's static law against an independent computation: for the (nearly static) foot, the
// bush balances the ground's wrench and the foot's weight about the joint, so K θ must equal that
// moment from the contact manifolds (ground truth), axis by axis, while the robot stands 2 s
// (sampled every 50 ms after the first 0.5 s). Returns the worst error and the largest deflection.
struct StaticLaw {
  double worst_rad = 0.0, largest_rad = 0.0;
};
StaticLaw staticLaw(const PlantConfig& plant, const SceneConfig& scene, const Configuration& q0) {
  BulletWorld world(defaultUrdfPath(), scene, {}, {}, {}, plant);
  world.reset(q0);
  const RobotModel& sim = world.simModel();
  const Eigen::Vector3d stiffness(plant.ankle.ankle_roll_stiffness_nm_rad, plant.ankle.ankle_pitch_stiffness_nm_rad,
                                  plant.ankle.ankle_yaw_stiffness_nm_rad);
  const int steps = static_cast<int>(std::lround(2.0 * scene.physics_rate_hz));
  const int sample = static_cast<int>(std::lround(0.05 * scene.physics_rate_hz));
  StaticLaw law;
  for (int k = 1; k <= steps; ++k) {
    world.step();
    if (k < steps / 4 || k % sample != 0) continue;
    for (bool left : {true, false}) {
      const int foot = sim.bodyIndex(left ? "l_foot" : "r_foot");
      const int sole = sim.requireFrame(left ? "l_sole" : "r_sole");
      const Eigen::Isometry3d X_W_foot = world.bodyPose(foot);
      const Eigen::Vector3d pivot = X_W_foot.translation();
      const Eigen::Vector3d sole_W = (X_W_foot * sim.frames[sole].X_body_frame).translation();
      const Vector6d& contact = left ? world.truth().left_contact_wrench_W : world.truth().right_contact_wrench_W;
      const Eigen::Vector3d weight(0.0, 0.0, -kGravity_mps2 * sim.bodies[foot].mass_kg);
      const Eigen::Vector3d moment_W = contact.head<3>() + (sole_W - pivot).cross(contact.tail<3>()) +
                                       (X_W_foot * sim.bodies[foot].com_B - pivot).cross(weight);
      const Eigen::Vector3d expected = (X_W_foot.linear().transpose() * moment_W).cwiseQuotient(stiffness);
      const Eigen::Vector3d deflection = world.ankleDeflection(left);
      law.worst_rad = std::max(law.worst_rad, (deflection - expected).cwiseAbs().maxCoeff());
      law.largest_rad = std::max(law.largest_rad, deflection.head<2>().cwiseAbs().maxCoeff());
    }
  }
  return law;
}

TEST_F(RealisticPlant, StaticDeflectionEqualsTorqueOverStiffness) {
  const StaticLaw law = staticLaw(noiselessPlant(), flatScene(), q0);
  EXPECT_GT(law.largest_rad, 1e-4);                  // the robot's weight does tilt the bushes measurably
  EXPECT_LT(law.worst_rad, 0.03 * law.largest_rad);  // foot inertia and bush damping: a few percent at most
}

// Bullet's implicit bush rows (AnkleBushRows.h, `ankle_integration: implicit`, experimental): at
// 1 kHz and the default stiffness they hold the static law within 3 % like the explicit law; ten
// times stiffer (20 000 N m/rad, ω dt = 9 on the free foot at 200 Hz, the explicit bound is 2)
// they stay bounded where the explicit law diverges, but Gauss-Seidel leaves the standing robot
// moving on them, so there the static law is not asserted (runner/sim/README.md).
TEST_F(RealisticPlant, ImplicitBushRowsHoldTheStaticLawAndStayBoundedWhenStiff) {
  PlantConfig plant = noiselessPlant();
  plant.ankle.ankle_integration = AnkleIntegration::kImplicit;
  const StaticLaw law = staticLaw(plant, flatScene(), q0);
  EXPECT_GT(law.largest_rad, 1e-4);
  EXPECT_LT(law.worst_rad, 0.03 * law.largest_rad);
  plant.ankle.ankle_roll_stiffness_nm_rad = plant.ankle.ankle_pitch_stiffness_nm_rad = 20000.0;
  plant.ankle.ankle_yaw_stiffness_nm_rad = 10000.0;
  const StaticLaw stiff = staticLaw(plant, flatScene(200.0), q0);
  EXPECT_LT(stiff.largest_rad, 0.05);
  plant.ankle.ankle_integration = AnkleIntegration::kExplicit;
  const StaticLaw explicit_law = staticLaw(plant, flatScene(200.0), q0);
  EXPECT_FALSE(explicit_law.largest_rad < 0.05) << "explicit: largest deflection " << explicit_law.largest_rad << " rad";
}

// The ZMP's first-order delay (issue 9 §1): a standing robot (no command latency, ground-truth
// CoP from the contact manifolds) whose ankle pitch targets step by 5 mrad. Through the PD servo
// in series with the bush, the CoP reaches 63 % of its 10–30 ms plateau after the time constant
// stated in runner/sim/README.md, 4 ms, within 20 %; with rigid feet it jumps in one step.
double copRiseTime63(const PlantConfig& plant, const Configuration& q0, const RobotModel& model, double& plateau_m) {
  BulletWorld world(defaultUrdfPath(), flatScene(), {}, {}, {}, plant);
  world.reset(q0);
  Eigen::VectorXd targets = q0.joints_rad;
  auto copX = [&] {
    const Vector6d& l = world.truth().left_contact_wrench_W;
    const Vector6d& r = world.truth().right_contact_wrench_W;
    return -(l[1] + r[1]) / (l[5] + r[5]);  // flat feet: both sole origins at x = 0 in half-sitting
  };
  for (int k = 0; k < 1000; ++k) {
    world.setJointTargets(targets);
    world.step();
  }
  const double c0 = copX();
  for (const char* name : {"L_ANKLE_P", "R_ANKLE_P"}) targets[model.jointIndex(name)] += 0.005;
  std::vector<double> response{0.0};
  for (int k = 1; k <= 30; ++k) {
    world.setJointTargets(targets);
    world.step();
    response.push_back(copX() - c0);
  }
  plateau_m = 0.0;
  for (int k = 10; k <= 30; ++k) plateau_m += response[k] / 21.0;
  for (int k = 1; k <= 30; ++k)
    if (response[k] >= 0.63 * plateau_m)
      return 1e-3 * (k - 1 + (0.63 * plateau_m - response[k - 1]) / (response[k] - response[k - 1]));
  return 1.0;
}

TEST_F(RealisticPlant, ZmpAnswersACopStepWithTheStatedTimeConstant) {
  constexpr double kStatedTimeConstant_s = 0.004;
  PlantConfig plant = noiselessPlant();
  plant.servo.command_latency_s = 0.0;
  double plateau = 0.0;
  const double t63 = copRiseTime63(plant, q0, model, plateau);
  EXPECT_GT(plateau, 0.02);  // a 5 mrad step moves the CoP by centimetres
  EXPECT_NEAR(t63, kStatedTimeConstant_s, 0.2 * kStatedTimeConstant_s);
  plant.ankle.ankle_flexibility = false;
  double rigid_plateau = 0.0;
  EXPECT_LT(copRiseTime63(plant, q0, model, rigid_plateau), 1e-3);  // rigid soles: no delay
}

// The PD servo in Bullet: the torque each motor row applies (its impulse / dt) is the backward-
// Euler PD torque of runner/config/ServoModel.h at the end-of-step state, K (q* − q) − D q̇, for the
// leg joints of a standing robot (within the solver's convergence after 10 iterations).
TEST_F(RealisticPlant, PdServoAppliesItsLaw) {
  PlantConfig plant = noiselessPlant();
  plant.servo.command_latency_s = 0.0;
  BulletWorld world(defaultUrdfPath(), flatScene(), {}, {}, {}, plant);
  world.reset(q0);
  for (int k = 0; k < 1500; ++k) {
    world.setJointTargets(q0.joints_rad);
    world.step();
  }
  const RobotModel& sim = world.simModel();
  int checked = 0;
  for (const char* name : {"L_KNEE_P", "R_KNEE_P", "L_HIP_P", "R_HIP_P", "L_ANKLE_P", "R_ANKLE_P"}) {
    const int j = sim.jointIndex(name);
    const PdServoGains g = pdServoGains(plant.servo, sim.joints[j].effort_limit_nm);
    const double q = world.sensors().joint_positions_rad[j], v = world.sensors().joint_velocities_rad_s[j];
    const double expected = g.stiffness_nm_rad * (q0.joints_rad[j] - q) - g.damping_nms_rad * v;
    const double applied = world.truth().joint_torques_nm[j];
    EXPECT_GT(std::abs(applied), 1.0) << name;  // the legs carry the robot's weight
    EXPECT_NEAR(applied, expected, 0.05 * std::abs(expected) + 0.05) << name;  // 10 Gauss-Seidel iterations: ankle 4 %
    ++checked;
  }
  EXPECT_EQ(checked, 6);
}

// Sensor latency: with sensor_latency_s = 5 ms at 1 kHz, every reading equals the undelayed
// world's reading of 5 steps before, exactly (the physics does not depend on the latency).
TEST_F(RealisticPlant, LatencyShiftsReadingsByOnePeriod) {
  PlantConfig delayed = noiselessPlant();
  PlantConfig immediate = delayed;
  immediate.sensors.sensor_latency_s = 0.0;
  BulletWorld a(defaultUrdfPath(), flatScene(), {}, {}, {}, delayed);
  BulletWorld b(defaultUrdfPath(), flatScene(), {}, {}, {}, immediate);
  a.reset(q0);
  b.reset(q0);
  const int knee = model.jointIndex("L_KNEE_P");
  std::vector<SensorReadings> history;
  Eigen::VectorXd targets = q0.joints_rad;
  int compared = 0;
  for (int k = 0; k < 600; ++k) {
    targets[knee] = q0.joints_rad[knee] + 0.05 * std::sin(6.0 * k * 1e-3);
    a.setJointTargets(targets);
    b.setJointTargets(targets);
    a.step();
    b.step();
    history.push_back(b.sensors());
    if (k >= 5) {
      const SensorReadings& now = a.sensors();
      const SensorReadings& then = history[k - 5];
      ASSERT_EQ(now.time_s, then.time_s);
      ASSERT_EQ(now.left_ankle_wrench, then.left_ankle_wrench);
      ASSERT_EQ(now.right_ankle_wrench, then.right_ankle_wrench);
      ASSERT_EQ(now.imu_linear_acceleration, then.imu_linear_acceleration);
      ASSERT_EQ(now.imu_angular_velocity, then.imu_angular_velocity);
      ASSERT_EQ(now.joint_positions_rad, then.joint_positions_rad);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 595);
  EXPECT_NE(history[100].joint_positions_rad[knee], history[300].joint_positions_rad[knee]);
}

// Noise and biases are drawn from the seeded generator: the same seed gives the same readings,
// another seed other readings; the default levels are on.
TEST_F(RealisticPlant, NoiseIsSeeded) {
  auto readings = [&](unsigned seed) {
    SensorNoiseConfig noise;
    noise.noise_seed = seed;
    BulletWorld world(defaultUrdfPath(), flatScene(), noise, {}, {}, realisticPlant());
    world.reset(q0);
    std::vector<Vector6d> out;
    for (int k = 0; k < 100; ++k) {
      world.step();
      Vector6d r;
      r << world.sensors().imu_angular_velocity, world.sensors().imu_linear_acceleration;
      out.push_back(r);
      out.push_back(world.sensors().left_ankle_wrench);
    }
    return out;
  };
  const auto a = readings(7), b = readings(7), c = readings(8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_GT((a[150] - c[150]).norm(), 1e-3);
}

// The gyro calibration at rest: with no white noise it is the per-run bias, the same for every
// reading period (the standing robot's own sway, ~0.004 rad/s here, is not part of it: the
// calibration models a robot held still); with noise the residual shrinks as
// sigma / sqrt(readings): 5 s of 200 Hz readings, sigma 0.003 rad/s, residual sd 9.5e-5 rad/s per
// axis, bounded at 5 sd. Zero on the ideal plant and with 0 s.
TEST_F(RealisticPlant, GyroCalibrationMeasuresTheBias) {
  SensorNoiseConfig noise;
  noise.noise_seed = 13;
  PlantConfig quiet = realisticPlant();
  quiet.sensors.gyro_white_noise_rad_s = 0.0;
  BulletWorld world(defaultUrdfPath(), flatScene(), noise, {}, {}, quiet);
  world.reset(q0);
  const Eigen::Vector3d calibrated = world.calibratedGyroBias(0.005);
  EXPECT_GT(calibrated.norm(), 1e-4);  // a bias of 0.002 rad/s per axis is drawn
  EXPECT_EQ(world.calibratedGyroBias(0.001), calibrated);
  BulletWorld noisy(defaultUrdfPath(), flatScene(), noise, {}, {}, realisticPlant());
  EXPECT_LT((noisy.calibratedGyroBias(0.005) - calibrated).cwiseAbs().maxCoeff(), 5 * 0.003 / std::sqrt(1000.0));
  PlantConfig uncalibrated = realisticPlant();
  uncalibrated.sensors.gyro_calibration_s = 0.0;
  EXPECT_EQ(BulletWorld(defaultUrdfPath(), flatScene(), noise, {}, {}, uncalibrated).calibratedGyroBias(0.005),
            Eigen::Vector3d::Zero());
  PlantConfig ideal;
  ideal.model = PlantModel::kIdeal;
  EXPECT_EQ(BulletWorld(defaultUrdfPath(), flatScene(), noise, {}, {}, ideal).calibratedGyroBias(0.005),
            Eigen::Vector3d::Zero());
}

// A push changes the robot's momentum by F T: in the air, with the servos holding the posture,
// the CoM drifts along x by (F / M) T (t_end − T / 2) after a push of length T from t = 0.
TEST_F(RealisticPlant, PushMovesTheCentreOfMassByItsImpulse) {
  BulletWorld world(defaultUrdfPath(), flatScene());
  Configuration q = q0;
  q.base_position_W.z() += 2.0;
  world.reset(q);
  Push push;
  push.time_s = 0.0;
  push.duration_s = 0.1;
  push.force_x_n = 100.0;
  push.link = "body";
  world.setPushes({push});
  const RobotModel& sim = world.simModel();
  KinematicsData data(sim);
  forwardKinematics(sim, world.configuration(), data);
  const double x0 = centerOfMass(data).x();
  for (int k = 0; k < 300; ++k) world.step();
  forwardKinematics(sim, world.configuration(), data);
  double mass = 0.0;
  for (const auto& b : sim.bodies) mass += b.mass_kg;
  const double expected = push.force_x_n / mass * push.duration_s * (0.3 - 0.5 * push.duration_s);
  EXPECT_NEAR(centerOfMass(data).x() - x0, expected, 0.01 * expected + 1e-4);  // one step of 1 ms: 0.4 %
  EXPECT_THROW(world.setPushes({Push{0.0, 0.1, 1.0, 0.0, 0.0, "no_such_link"}}), std::invalid_argument);
}

// `simulation.plant.pushes` is a list of maps; each push's leaves are stored with the run's
// parameters, and a map where the list belongs is a one-line error naming the file and the key.
TEST(PushesInExperimentFiles, ReadAsAListOfMaps) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "stairlab-pushes";
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "push.yaml").string(), bad = (dir / "bad.yaml").string();
  std::ofstream(good) << "gait: {footsteps: flat}\nsimulation:\n  plant:\n    model: realistic\n    pushes:\n"
                         "      - {time_s: 1.5, duration_s: 0.1, force_x_n: 40, link: body}\n"
                         "      - {time_s: 3.0, force_y_n: -20}\n";
  std::ofstream(bad) << "gait: {footsteps: flat}\nsimulation:\n  plant:\n    pushes: {time_s: 1.0}\n";
  const ExperimentConfig e = loadExperiment(good);
  ASSERT_EQ(e.simulation.plant.pushes.size(), 2u);
  EXPECT_EQ(e.simulation.plant.model, PlantModel::kRealistic);
  EXPECT_EQ(e.simulation.plant.pushes[0].force_x_n, 40.0);
  EXPECT_EQ(e.simulation.plant.pushes[1].force_y_n, -20.0);
  EXPECT_EQ(e.simulation.plant.pushes[1].duration_s, 0.1);  // default
  bool stored = false;
  for (const auto& [key, text] : flattenedParameters(e))
    if (key == "simulation.plant.pushes.1.time_s") stored = text == "3";
  EXPECT_TRUE(stored);
  try {
    loadExperiment(bad);
    FAIL() << "a map where a list belongs was accepted";
  } catch (const YamlConfigError& error) {
    EXPECT_EQ(std::string(error.what()), bad + ": key 'simulation.plant.pushes': expected a list of maps, got a map");
  }
}

// A sweep's child runs the resolved config it is handed: the pushes' list elements
// ("simulation.plant.pushes.1.time_s") load back onto a config that has no pushes yet.
TEST(PushesInExperimentFiles, SurviveTheResolvedConfigRoundTrip) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "stairlab-pushes-resolved";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "push.yaml").string();
  std::ofstream(path) << "gait: {footsteps: flat}\nsimulation:\n  plant:\n    pushes:\n"
                         "      - {time_s: 1.5, duration_s: 0.1, force_x_n: 40, link: body}\n"
                         "      - {time_s: 3.0, force_y_n: -20}\n";
  const ExperimentConfig e = loadExperiment(path);
  const ExperimentConfig back = loadResolvedConfig(resolvedConfigDocument(e, modelFileHashes(e)), "test");
  ASSERT_EQ(back.simulation.plant.pushes.size(), 2u);
  EXPECT_EQ(back.simulation.plant.pushes[1].force_y_n, -20.0);
  EXPECT_EQ(resolvedConfigJson(back), resolvedConfigJson(e));
}

// The physics step is a hot path: the realistic plant's bushes, servo delay line, filters, noise
// and sensor delay line allocate nothing per step, with a push active.
TEST_F(RealisticPlant, StepAllocatesNothing) {
  if (!testing::AllocationScope::supported()) GTEST_SKIP() << "needs glibc";
  BulletWorld world(defaultUrdfPath(), flatScene(), {}, {}, {}, realisticPlant());
  world.reset(q0);
  world.setPushes({Push{0.05, 0.2, 20.0, 0.0, 0.0, "body"}});
  Eigen::VectorXd targets = q0.joints_rad;
  for (int k = 0; k < 20; ++k) world.step();
  testing::AllocationScope scope;
  for (int k = 0; k < 200; ++k) {
    targets[0] = q0.joints_rad[0] + 1e-4 * k;
    world.setJointTargets(targets);
    world.step();
  }
  EXPECT_EQ(scope.count(), 0);
}

// The per-reading noise is a pure function of (seed, time, channel) with unit variance, so a
// reading at time t carries the same noise whatever the physics rate.
TEST(SensorNoise, CounterBasedGaussianIsStandardAndPure) {
  double sum = 0.0, sum_sq = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double x = gaussianAt(42, 0.005 * k, 3);
    sum += x;
    sum_sq += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.03);           // 4 standard errors
  EXPECT_NEAR(sum_sq / n, 1.0, 0.04);
  EXPECT_EQ(gaussianAt(42, 1.25, 3), gaussianAt(42, 0.25 + 1.0, 3));
  EXPECT_NE(gaussianAt(42, 1.25, 3), gaussianAt(42, 1.25, 4));
  EXPECT_NE(gaussianAt(42, 1.25, 3), gaussianAt(43, 1.25, 3));
}

}  // namespace
}  // namespace stairlab
