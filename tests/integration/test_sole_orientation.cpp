// The trace's sole orientation (runner/sim/TraceRow: left/right_sole_roll_rad and _pitch_rad,
// truth from the engine's body poses): its sign convention against the leg's joint chain and
// flat soles under a robot standing on its ankle bushes, in both engines; and, in a realistic
// climb, the swing sole reaching the paper's code's takeoff pitch while the stance sole stays flat.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/sim/ClosedLoop.h"
#include "runner/sim/SimWorld.h"
#include "runner/sim/TraceRow.h"
#include "stabilizer/WalkingController.h"
#include "tests/integration/EngineScenes.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

class SoleOrientation : public testing::TestWithParam<std::string> {
 protected:
  RobotModel model = loadRobotModel(defaultUrdfPath());
  Eigen::VectorXd half_sitting = loadHalfSitting(model, defaultHalfSittingPath());
  Configuration q0 = halfSittingOnGround(model, half_sitting);
};

TraceRow rowOf(const SimWorld& world, const RobotModel& model) {
  Configuration q(model);
  world.readConfiguration(q);
  TraceRow row;
  fillTraceRow(ControllerDiagnostics{}, world, traceSoleFrames(world.simModel()), q, Eigen::Quaterniond::Identity(), row);
  return row;
}

// HRP-4's hip, knee and ankle pitch axes and the root's pitch are all the y axis, the ankle roll
// axis x, and l_sole/r_sole carry the ankle's axes: with no hip yaw or roll, the sole's pitch is
// the root's pitch plus the leg's three pitch angles and its roll the ankle roll. Exact
// kinematics, so to round-off (1e-9 rad); positive pitch = toe down, as the field list states.
TEST_P(SoleOrientation, FollowsTheLegsJointChain) {
  const std::unique_ptr<SimWorld> world = makeSimWorld(defaultUrdfPath(), flatScene(GetParam()), {}, {}, {}, realisticPlant());
  Configuration q = q0;
  const double root_pitch = 0.05;
  q.base_orientation_W = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(root_pitch, Eigen::Vector3d::UnitY());
  q.base_position_W.z() += 0.3;
  q.joints_rad[model.jointIndex("L_ANKLE_P")] += 0.2;
  q.joints_rad[model.jointIndex("R_ANKLE_R")] += 0.1;
  world->setConfiguration(q);
  const TraceRow row = rowOf(*world, model);
  auto legPitch = [&](const std::string& side) {
    return q.joints_rad[model.jointIndex(side + "_HIP_P")] + q.joints_rad[model.jointIndex(side + "_KNEE_P")] +
           q.joints_rad[model.jointIndex(side + "_ANKLE_P")];
  };
  EXPECT_NEAR(row.left_sole_pitch_rad, root_pitch + legPitch("L"), 1e-9);
  EXPECT_NEAR(row.left_sole_roll_rad, 0.0, 1e-9);
  EXPECT_NEAR(row.right_sole_pitch_rad, root_pitch + legPitch("R"), 1e-9);
  EXPECT_NEAR(row.right_sole_roll_rad, 0.1, 1e-9);
  EXPECT_GT(row.left_sole_pitch_rad, 0.2);  // the toe went down
}

// Standing at half-sitting on the realistic plant with the servos holding it (no controller), the
// robot sways on its bushes (pitch deflection up to about 3 mrad) while the soles rest on the
// ground: over the second second, every sole angle stays below 1 mrad (a 0.2 mm difference of
// contact penetration along the 0.224 m sole; Bullet reaches 0.75 mrad, MuJoCo 0.2) and below half
// the largest bush deflection, so the columns follow the sole, not the ankle above the bush.
TEST_P(SoleOrientation, StandingSolesStayFlatOnTheirBushes) {
  const std::unique_ptr<SimWorld> world = makeSimWorld(defaultUrdfPath(), flatScene(GetParam()), {}, {}, {}, realisticPlant());
  world->reset(q0);
  const int steps = static_cast<int>(std::lround(2.0 / world->physicsStep()));
  double sole_max = 0.0, bush_max = 0.0;
  for (int k = 1; k <= steps; ++k) {
    world->step();
    if (2 * k < steps || k % 20 != 0) continue;
    const TraceRow row = rowOf(*world, model);
    for (double a : {row.left_sole_roll_rad, row.left_sole_pitch_rad, row.right_sole_roll_rad, row.right_sole_pitch_rad})
      sole_max = std::max(sole_max, std::abs(a));
    for (bool left : {true, false}) bush_max = std::max(bush_max, world->ankleDeflection(left).head<2>().cwiseAbs().maxCoeff());
  }
  EXPECT_LT(sole_max, 1e-3);
  EXPECT_LT(sole_max, 0.5 * bush_max) << "bush deflection " << bush_max << " rad";
}

INSTANTIATE_TEST_SUITE_P(BothEngines, SoleOrientation, testing::Values("bullet", "mujoco"),
                         [](const testing::TestParamInfo<std::string>& info) { return info.param; });

std::map<std::string, std::vector<std::string>> readCsvColumns(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  if (line.rfind('#', 0) == 0) std::getline(in, line);  // the format line (runner/common/TraceFormat.h)
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string field; std::getline(header, field, ',');) names.push_back(field);
  std::map<std::string, std::vector<std::string>> columns;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string field;
    for (size_t i = 0; i < names.size() && std::getline(row, field, ','); ++i) columns[names[i]].push_back(field);
  }
  return columns;
}

// The first single support of the Fig. 4 climb on the realistic plant (Bullet, 1 kHz), traced up
// to 0.2 s after its takeoff phase: the right foot swings (the paper's code's order) and its sole,
// commanded to the takeoff pitch 0.6 rad toe down at the end of takeoff, reaches it within
// 0.05 rad (servo lag and the free foot on its bush: 0.586 rad measured); the loaded left sole
// stays within 0.02 rad of flat (1.3 mrad measured), far from any takeoff-like rotation.
TEST(SoleOrientationInAClimb, SwingSoleReachesTheTakeoffPitch) {
  const fs::path dir = fs::path(testing::TempDir()) / ("stairlab_sole_orientation_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string experiment = std::string(STAIRLAB_SOURCE_DIR) + "/experiments/paper-fig4-com-admittance.yaml";
  ExperimentConfig e = loadExperiment(experiment, {"simulation.plant.model=realistic"});
  const double takeoff_s = e.gait.swing.takeoff_duration_s;
  const double pitch_target = e.gait.swing.takeoff_pitch_right_rad;
  ClosedLoopSetup setup = closedLoopSetup(e);
  setup.duration_s = e.gait.plan.initial_double_support_s + takeoff_s + 0.2;
  setup.trace_path = (dir / "trace.csv").string();
  const ClosedLoopMetrics m = runClosedLoop(setup);
  ASSERT_EQ(m.fell, 0);
  auto columns = readCsvColumns(setup.trace_path);
  fs::remove_all(dir);
  const auto& phase = columns["phase"];
  double swing_max = -1.0, stance_max = 0.0;
  int single_support_rows = 0;
  for (size_t i = 0; i < phase.size(); ++i) {
    if (phase[i] != "single_support") continue;
    ++single_support_rows;
    EXPECT_EQ(std::stod(columns["right_fz_target_n"][i]), 0.0) << "the right foot swings first";
    swing_max = std::max(swing_max, std::stod(columns["right_sole_pitch_rad"][i]));
    stance_max = std::max(stance_max, std::abs(std::stod(columns["left_sole_pitch_rad"][i])));
  }
  ASSERT_GT(single_support_rows, static_cast<int>(takeoff_s / setup.control_period_s));
  EXPECT_NEAR(swing_max, pitch_target, 0.05);
  EXPECT_LT(stance_max, 0.02);
}

}  // namespace
}  // namespace stairlab
