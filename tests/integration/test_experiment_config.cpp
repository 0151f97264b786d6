// Experiment files and command-line overrides (runner/experiment/ExperimentConfig.h): the shipped experiments
// load, defaults are the paper's gains, overrides reach nested keys, and every bad input gives a
// one-line error naming its source, the dotted key and the expected form.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "runner/cli/KeysCommand.h"
#include "runner/common/Json.h"
#include "runner/config/ConvergedPhysicsRate.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/FieldDomains.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/sweep/SweepSpec.h"
#include "runner/tune/TuneSpec.h"
#include "stabilizer/WalkingPlan.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

const std::string kRoot = STAIRLAB_SOURCE_DIR;
const std::string kAirbus = kRoot + "/experiments/paper-airbus-staircase.yaml";
const std::string kFig4 = kRoot + "/experiments/paper-fig4-com-admittance.yaml";
const std::string kFlat = kRoot + "/experiments/flat-walk.yaml";

// A fresh directory per test so files never collide between tests or runs.
std::string scratchDir() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(testing::TempDir()) / "stairlab_experiment_config" / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string writeFile(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// The message of the YamlConfigError that loading throws ("" if none is thrown).
std::string loadError(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    loadExperiment(path, overrides);
  } catch (const YamlConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ExperimentConfig, EveryShippedExperimentLoads) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kRoot + "/experiments")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(loadExperiment(entry.path().string(), {}));
    std::ifstream in(entry.path());
    std::string first_line;
    std::getline(in, first_line);
    EXPECT_EQ(first_line.rfind("# ", 0), 0u) << "starts with a comment saying what it reproduces";
    ++count;
  }
  EXPECT_GE(count, 3);
}

TEST(ExperimentConfig, AirbusStaircaseIsThePapersExperiment) {
  const ExperimentConfig c = loadExperiment(kAirbus, {});
  EXPECT_EQ(c.name, "paper-airbus-staircase");
  EXPECT_EQ(c.scene_file, kRoot + "/assets/scenes/airbus-staircase.yaml");
  EXPECT_EQ(c.robot.urdf, kRoot + "/assets/hrp4/hrp4.urdf");
  EXPECT_EQ(c.scene.num_steps, 5);
  EXPECT_EQ(c.scene.step_height_m, 0.185);
  EXPECT_EQ(c.scene.step_length_m, 0.24);
  EXPECT_EQ(c.gait.footsteps, "stairs");
  EXPECT_EQ(c.gait.plan.stair_mode, StairMode::kBothFeetPerTread);
  EXPECT_EQ(c.gait.plan.single_support_s, 1.4);
  EXPECT_EQ(c.gait.plan.double_support_s, 0.2);
  EXPECT_EQ(c.gait.plan.swing_height_m, 0.24);
  EXPECT_TRUE(c.sweep_text.empty());
}

// Issue 22: one override climbs a higher staircase or another stair mode; the swing apex the user
// did not set (or set less specifically than the rise) follows the scene, and the load says so.
TEST(ExperimentConfig, SwingApexFollowsARiseSetMoreSpecifically) {
  const ExperimentConfig paper = loadExperiment(kAirbus, {});
  EXPECT_EQ(paper.gait.plan.swing_height_m, 0.24);
  EXPECT_TRUE(paper.derived.empty()) << "nothing is derived at the paper's rise";
  EXPECT_EQ(loadExperiment(kAirbus, {"scene.step_height_m=0.15"}).gait.plan.swing_height_m, 0.24) << "only raised";

  const ExperimentConfig high = loadExperiment(kAirbus, {"scene.step_height_m=0.24"});
  EXPECT_EQ(high.gait.plan.swing_height_m, 0.24 + kSwingClearance_m);
  // Above the paper's rise the high-rise plan: earlier CoM lift, footsteps set back, the torso leaning further.
  EXPECT_EQ(high.gait.com_lift.com_lift_before_s, 1.0);
  EXPECT_EQ(high.gait.com_lift.com_lift_after_s, 0.8);
  EXPECT_EQ(high.gait.plan.com_height_m, 0.78) << "the paper's CoM height, with the lean";
  EXPECT_EQ(high.gait.plan.tread_setback_m, 0.05);
  EXPECT_EQ(high.gait.plan.trailing_tread_setback_m, 0.05);
  EXPECT_EQ(high.stabilizer.walking.chest_pitch_rad, 0.3) << "the torso leans further forward";
  EXPECT_EQ(paper.stabilizer.walking.chest_pitch_rad, 0.2) << "the paper's lean at the paper's rise";
  EXPECT_EQ(loadExperiment(kAirbus, {"scene.step_height_m=0.24", "stabilizer.walking.chest_pitch_rad=0.25"})
                .stabilizer.walking.chest_pitch_rad,
            0.25)
      << "a lean given as specifically as the rise stays";
  EXPECT_EQ(loadExperiment(kAirbus, {"scene.step_height_m=0.24", "gait.com_height_m=0.8"}).gait.plan.com_height_m, 0.8);
  ASSERT_EQ(high.derived.size(), 6u);
  EXPECT_EQ(high.derived[0].rfind("gait.swing_height_m = 0.295 m (derived from scene.step_height_m = 0.24", 0), 0u)
      << high.derived[0];
  EXPECT_NE(resolvedConfigJson(high).find("\"gait.swing_height_m\": 0.295"), std::string::npos) << "stored as run";

  const ExperimentConfig one = loadExperiment(kAirbus, {"gait.stair_mode=one_foot_per_tread"});
  EXPECT_EQ(one.gait.plan.swing_height_m, 2 * 0.185 + kSwingClearance_m);
  EXPECT_EQ(one.gait.plan.single_support_s, 2.0) << "the timing measured to climb two rises per swing";
  EXPECT_EQ(one.gait.swing.takeoff_pitch_pivot, "clear_edge") << "the toe off the floor during the slow lift";
  EXPECT_EQ(one.derived.size(), 3u);
  EXPECT_EQ(loadExperiment(kAirbus, {"gait.stair_mode=one_foot_per_tread", "gait.takeoff_pitch_pivot=sole_centre"})
                .gait.swing.takeoff_pitch_pivot,
            "sole_centre");
  EXPECT_EQ(loadExperiment(kAirbus).gait.swing.takeoff_pitch_pivot, "sole_centre") << "the paper's code";
  EXPECT_EQ(loadExperiment(kAirbus, {"gait.stair_mode=one_foot_per_tread", "gait.single_support_s=1.5"})
                .gait.plan.single_support_s,
            1.5);
  EXPECT_NO_THROW(makeWalkingPlan(one.scene, one.gait));

  // Set as specifically as the rise: kept.
  EXPECT_EQ(loadExperiment(kAirbus, {"scene.step_height_m=0.24", "gait.swing_height_m=0.27"}).gait.plan.swing_height_m, 0.27);
  // An experiment without an apex on a scene file with a high rise: the default is no one's choice.
  const std::string dir = scratchDir();
  writeFile(dir, "high.yaml", "num_steps: 2\nstep_height_m: 0.26\n");
  const std::string unset = writeFile(dir, "unset.yaml", "scene: high.yaml\n");
  EXPECT_EQ(loadExperiment(unset).gait.plan.swing_height_m, 0.315);
  const std::string set = writeFile(dir, "set.yaml", "scene: high.yaml\ngait:\n  swing_height_m: 0.3\n");
  EXPECT_EQ(loadExperiment(set).gait.plan.swing_height_m, 0.3);
}

// Issue 21: no file or override sets scene.physics_rate_hz, so each engine and plant runs at its
// converged rate (runner/config/ConvergedPhysicsRate.h), stored as run and said in one line; a
// rate set anywhere is kept.
TEST(ExperimentConfig, PhysicsRateFollowsTheEngineAndPlant) {
  const auto rate = [](const std::vector<std::string>& overrides) { return loadExperiment(kAirbus, overrides).scene.physics_rate_hz; };
  const auto table = [](const char* engine, const char* plant) {
    for (const auto& row : kConvergedPhysicsRates)
      if (std::string(row.engine) == engine && std::string(row.plant) == plant) return row.rate_hz;
    ADD_FAILURE() << engine << " " << plant << " not in the table";
    return 0.0;
  };
  for (const auto& row : kConvergedPhysicsRates) {
    SCOPED_TRACE(std::string(row.engine) + " " + row.plant);
    const double steps = row.rate_hz * 0.005;
    EXPECT_EQ(steps, std::round(steps)) << "a whole number of physics steps per 5 ms control period";
  }
  EXPECT_EQ(table("bullet", "realistic"), 1000.0) << "Bullet's figures and runs stay at 1 kHz";
  EXPECT_NE(table("mujoco", "realistic"), table("bullet", "realistic")) << "a rate per engine";

  const ExperimentConfig paper = loadExperiment(kAirbus, {});
  EXPECT_EQ(paper.scene.physics_rate_hz, table("bullet", "realistic"));
  EXPECT_TRUE(paper.derived.empty()) << "Bullet keeps the rate it had: nothing to say";
  EXPECT_EQ(rate({"simulation.plant.model=ideal"}), table("bullet", "ideal"));
  EXPECT_EQ(rate({"simulation.plant.ankle.ankle_flexibility=false"}), table("bullet", "rigid"));
  EXPECT_EQ(rate({"scene.engine=mujoco", "simulation.plant.model=ideal"}), table("mujoco", "ideal"));
  EXPECT_EQ(rate({"scene.engine=mujoco", "simulation.plant.ankle.ankle_flexibility=false"}), table("mujoco", "rigid"));

  const ExperimentConfig mujoco = loadExperiment(kAirbus, {"scene.engine=mujoco"});
  EXPECT_EQ(mujoco.scene.physics_rate_hz, table("mujoco", "realistic"));
  ASSERT_EQ(mujoco.derived.size(), 1u);
  EXPECT_EQ(mujoco.derived[0].rfind("scene.physics_rate_hz = " + jsonNumber(table("mujoco", "realistic")) +
                                        " Hz (derived from scene.engine = mujoco and simulation.plant.model = realistic: ",
                                    0),
            0u)
      << mujoco.derived[0];
  EXPECT_NE(resolvedConfigJson(mujoco).find("\"scene.physics_rate_hz\": " + jsonNumber(table("mujoco", "realistic"))),
            std::string::npos)
      << "stored as run";

  // Another control period: the next whole number of physics steps at or above the table's rate.
  const double period_s = 0.004;
  const double steps = std::ceil(table("mujoco", "realistic") * period_s - 1e-9);
  EXPECT_EQ(rate({"scene.engine=mujoco", "simulation.control_period_s=0.004"}), steps / period_s);
  EXPECT_EQ(rate({"simulation.control_period_s=0.001"}), 1000.0);
  EXPECT_EQ(rate({"simulation.control_period_s=0.0055"}), 6 / 0.0055) << "6 steps: the largest step within 1 ms";

  // Set on the command line, in an inline scene or in a scene file: kept, nothing derived.
  const ExperimentConfig set = loadExperiment(kAirbus, {"scene.engine=mujoco", "scene.physics_rate_hz=1000"});
  EXPECT_EQ(set.scene.physics_rate_hz, 1000.0);
  EXPECT_TRUE(set.derived.empty());
  const std::string dir = scratchDir();
  writeFile(dir, "fast.yaml", "num_steps: 1\nphysics_rate_hz: 4000\n");
  EXPECT_EQ(loadExperiment(writeFile(dir, "file.yaml", "scene: fast.yaml\n"), {"scene.engine=mujoco"}).scene.physics_rate_hz,
            4000.0);
  EXPECT_EQ(loadExperiment(writeFile(dir, "inline.yaml", "scene: {num_steps: 1, engine: mujoco, physics_rate_hz: 800}\n"))
                .scene.physics_rate_hz,
            800.0);
  EXPECT_EQ(loadExperiment(writeFile(dir, "engine.yaml", "scene: {num_steps: 1, engine: mujoco}\n")).scene.physics_rate_hz,
            table("mujoco", "realistic"))
      << "the engine set in a file derives as on the command line";
}

TEST(ExperimentConfig, Fig4HasOneInlineStepAndAZipSweep) {
  const ExperimentConfig c = loadExperiment(kFig4, {});
  EXPECT_TRUE(c.scene_file.empty());
  EXPECT_EQ(c.scene.num_steps, 1);
  EXPECT_EQ(c.scene.step_height_m, 0.185);
  EXPECT_EQ(c.stabilizer.admittance.com_x, 20.0);
  EXPECT_EQ(c.stabilizer.admittance.com_y, 10.0);
  ASSERT_TRUE(c.sweep.IsMap());
  EXPECT_EQ(c.sweep["mode"].as<std::string>(), "zip");
  EXPECT_EQ(c.sweep["parameters"]["stabilizer.admittance.com_x"].as<std::vector<double>>(),
            (std::vector<double>{0, 20}));
  EXPECT_EQ(c.sweep["parameters"]["stabilizer.admittance.com_y"].as<std::vector<double>>(),
            (std::vector<double>{0, 10}));
  EXPECT_EQ(YAML::Load(c.sweep_text)["mode"].as<std::string>(), "zip");
}

TEST(ExperimentConfig, FlatWalkIsTenFlatSteps) {
  const ExperimentConfig c = loadExperiment(kFlat, {});
  EXPECT_EQ(c.scene.num_steps, 0);
  EXPECT_EQ(c.gait.footsteps, "flat");
  EXPECT_EQ(c.gait.plan.num_flat_steps, 10);
  EXPECT_EQ(c.gait.plan.step_length_m, 0.2);
}

// A stand loads on a scene without stairs (the standing push) and on the staircase, where it
// plans no step either.
TEST(ExperimentConfig, StandIsAPlanWithoutSteps) {
  const ExperimentConfig push =
      loadExperiment(std::string(STAIRLAB_SOURCE_DIR) + "/experiments/phenomena-standing-push.yaml", {});
  EXPECT_EQ(push.gait.footsteps, "stand");
  EXPECT_EQ(push.scene.num_steps, 0);
  EXPECT_EQ(makeWalkingPlan(push.scene, push.gait).numSteps(), 0);
  const ExperimentConfig stairs = loadExperiment(kAirbus, {"gait.footsteps=stand"});
  EXPECT_EQ(stairs.scene.num_steps, 5);
  EXPECT_EQ(makeWalkingPlan(stairs.scene, stairs.gait).numSteps(), 0);
}

// Paper, Sec. III and IV: kp 5 Hz, ki 20 Hz, kz 2 Hz, T_i 20 s; A_cop 0.01, A_dfz 1e-4,
// A_com (20, 10); HRP-4's 5 ms loop. Both the struct defaults and the staircase file.
TEST(ExperimentConfig, DefaultsAreThePapersGains) {
  const ExperimentConfig defaults;
  const ExperimentConfig file = loadExperiment(kAirbus, {});
  for (const ExperimentConfig* c : {&defaults, &file}) {
    const StabilizerConfig& s = c->stabilizer;
    EXPECT_EQ(s.dcm.kp, 5.0);
    EXPECT_EQ(s.dcm.ki, 20.0);
    EXPECT_EQ(s.dcm.kz, 2.0);
    EXPECT_EQ(s.dcm.integrator_time_s, 20.0);
    EXPECT_EQ(s.admittance.cop_x, 0.01);
    EXPECT_EQ(s.admittance.cop_y, 0.01);
    EXPECT_EQ(s.admittance.dfz, 1e-4);
    EXPECT_EQ(s.admittance.com_x, 20.0);
    EXPECT_EQ(s.admittance.com_y, 10.0);
    EXPECT_EQ(c->simulation.control_period_s, 0.005);
    EXPECT_EQ(c->simulation.duration_s, 0.0);
    EXPECT_EQ(c->simulation.seed, 0u);
  }
  // The file writes the defaults out: every stabilizer leaf agrees, the pelvis-upright weight too
  // (the paper's code's 100; its text prints 10).
  EXPECT_EQ(defaults.stabilizer.ik.pelvis_weight, 100.0);
  const auto a = flattenedParameters(defaults), b = flattenedParameters(file);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].first.rfind("stabilizer.", 0) == 0) {
      EXPECT_EQ(a[i], b[i]);
    }
}

// Every shipped experiment uses the paper's code's pelvis-upright weight and swing height law
// (issue 18: with the text's 10 and the knots law the root link leaned back 0.46 rad on stairs).
TEST(ExperimentConfig, ShippedExperimentsUseThePaperCodesPelvisWeightAndSwingLaw) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(STAIRLAB_SOURCE_DIR) + "/experiments")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const auto config = loadExperiment(entry.path().string(), {});
    EXPECT_EQ(config.stabilizer.ik.pelvis_weight, 100.0);
    EXPECT_EQ(config.gait.swing.swing_height_profile, "half_swing");
    ++files;
  }
  EXPECT_GE(files, 7);
}

TEST(ExperimentConfig, OverridesSetNestedValues) {
  const ExperimentConfig c = loadExperiment(
      kAirbus, {"stabilizer.dcm.kp=8", "scene.step_height_m=0.15", "gait.stair_mode=one_foot_per_tread",
                "gait.swing_height_m=0.34", "robot.locked_joints=[NECK_Y, NECK_P]", "simulation.encoder_noise_rad=1e-4"});
  EXPECT_EQ(c.stabilizer.dcm.kp, 8.0);
  EXPECT_EQ(c.stabilizer.dcm.ki, 20.0);
  EXPECT_EQ(c.scene.step_height_m, 0.15);
  EXPECT_EQ(c.scene.num_steps, 5) << "the rest of the scene still comes from the scene file";
  EXPECT_EQ(c.gait.plan.stair_mode, StairMode::kOneFootPerTread);
  EXPECT_EQ(c.robot.locked_joints, (std::vector<std::string>{"NECK_Y", "NECK_P"}));
  EXPECT_EQ(c.simulation.noise.encoder_noise_rad, 1e-4);
}

TEST(ExperimentConfig, SceneMapTakesAFileThenInlineKeysThenOverrides) {
  const std::string dir = scratchDir();
  writeFile(dir, "my-scene.yaml", "num_steps: 3\nstep_height_m: 0.1\nfriction: 0.9\n");
  const std::string path = writeFile(dir, "e.yaml", "scene:\n  file: my-scene.yaml\n  friction: 0.5\n  step_height_m: 0.12\n");
  const ExperimentConfig c = loadExperiment(path, {"scene.step_height_m=0.14"});
  EXPECT_EQ(c.scene_file, fs::path(dir + "/my-scene.yaml").lexically_normal().string())
      << "relative paths not under assets/ resolve against the experiment's directory";
  EXPECT_EQ(c.scene.num_steps, 3);
  EXPECT_EQ(c.scene.friction, 0.5);
  EXPECT_EQ(c.scene.step_height_m, 0.14);
  EXPECT_EQ(c.scene.step_length_m, SceneConfig{}.step_length_m);

  const ExperimentConfig flat = loadExperiment(path, {"scene.file=assets/scenes/flat.yaml", "gait.footsteps=flat"});
  EXPECT_EQ(flat.scene_file, kRoot + "/assets/scenes/flat.yaml");
  EXPECT_EQ(flat.scene.num_steps, 0) << "scene.file on the command line replaces the file";
  EXPECT_EQ(flat.scene.friction, 0.5) << "inline keys still apply over the replaced file";
}

TEST(ExperimentConfig, UnknownKeyInFileNamesFileAndKey) {
  const std::string dir = scratchDir();
  const std::string path = writeFile(dir, "e.yaml", "stabilizer:\n  dcm:\n    kpp: 3\n");
  EXPECT_EQ(loadError(path),
            path + ": unknown key 'stabilizer.dcm.kpp' (expected one of: integrator_saturation_m, integrator_time_s, ki, kp, kz)");
  const std::string group = writeFile(dir, "g.yaml", "stabilizer:\n  dmc:\n    kp: 3\n");
  EXPECT_EQ(loadError(group).rfind(group + ": unknown key 'stabilizer.dmc' (expected one of: admittance, dcm,", 0), 0u)
      << loadError(group);
  const std::string section = writeFile(dir, "s.yaml", "gait: {}\nstabiliser: {}\n");
  EXPECT_EQ(loadError(section), section + ": unknown key 'stabiliser' (expected one of: name, robot, scene, gait, "
                                          "stabilizer, simulation, sweep, tune)");
  const std::string scene_file = writeFile(dir, "scene.yaml", "num_steps: 2\nstep_hieght_m: 0.1\n");
  const std::string uses = writeFile(dir, "u.yaml", "scene: scene.yaml\n");
  EXPECT_EQ(loadError(uses).rfind(fs::path(scene_file).lexically_normal().string() + ": unknown key 'scene.step_hieght_m'", 0), 0u)
      << loadError(uses);
}

TEST(ExperimentConfig, UnknownOverrideNamesCommandLine) {
  EXPECT_EQ(loadError(kAirbus, {"stabilizer.dcm.kpp=8"}),
            "command line: unknown key 'stabilizer.dcm.kpp' (did you mean 'stabilizer.dcm.kp'?)");
  EXPECT_EQ(loadError(kAirbus, {"stabilizer.kp=8"}),
            "command line: unknown key 'stabilizer.kp' (did you mean 'stabilizer.dcm.kp'?)");
  EXPECT_EQ(loadError(kAirbus, {"scene.step_hight_m=0.1"}),
            "command line: unknown key 'scene.step_hight_m' (did you mean 'scene.step_height_m'?)");
  EXPECT_EQ(loadError(kAirbus, {"stabilizer.dcm.x=1"}),
            "command line: unknown key 'stabilizer.dcm.x' (keys under 'stabilizer.dcm': kp, ki, kz, integrator_time_s, "
            "integrator_saturation_m)");
  EXPECT_EQ(loadError(kAirbus, {"zzzz.qqqq=1"}).rfind("command line: unknown key 'zzzz.qqqq'", 0), 0u);
  EXPECT_EQ(loadError(kAirbus, {"kp"}), "command line: override 'kp': expected section.key=value");
  EXPECT_EQ(loadError(kAirbus, {"kp=5"}), "command line: override 'kp=5': expected section.key=value");
}

TEST(ExperimentConfig, IllTypedValuesNameTheExpectedForm) {
  const std::string dir = scratchDir();
  const auto error = [&](const std::string& name, const std::string& text) {
    return loadError(writeFile(dir, name, text));
  };
  EXPECT_EQ(error("a.yaml", "stabilizer:\n  dcm:\n    kp: abc\n"),
            dir + "/a.yaml: key 'stabilizer.dcm.kp': expected a finite number, got 'abc'");
  EXPECT_EQ(error("b.yaml", "scene:\n  num_steps: 1.5\n"),
            dir + "/b.yaml: key 'scene.num_steps': expected an integer, got '1.5'");
  EXPECT_EQ(error("c.yaml", "stabilizer:\n  dcm:\n    kp: .nan\n"),
            dir + "/c.yaml: key 'stabilizer.dcm.kp': expected a finite number, got '.nan'");
  EXPECT_EQ(error("d.yaml", "gait:\n  stair_mode: zigzag\n"),
            dir + "/d.yaml: key 'gait.stair_mode': expected one of 'both_feet_per_tread', 'one_foot_per_tread', got 'zigzag'");
  EXPECT_EQ(error("e.yaml", "gait:\n  first_swing_foot: up\n"),
            dir + "/e.yaml: key 'gait.first_swing_foot': expected one of 'left', 'right', got 'up'");
  EXPECT_EQ(error("f.yaml", "robot:\n  locked_joints: NECK_Y\n"),
            dir + "/f.yaml: key 'robot.locked_joints': expected a list of strings such as [a, b], got 'NECK_Y'");
  EXPECT_EQ(error("g.yaml", "simulation:\n  seed: -1\n"),
            dir + "/g.yaml: key 'simulation.seed': expected a non-negative integer, got '-1'");
  EXPECT_EQ(error("h.yaml", "stabilizer:\n  dcm: 5\n"),
            dir + "/h.yaml: key 'stabilizer.dcm': expected a map of keys, got '5'");
  EXPECT_EQ(loadError(kAirbus, {"stabilizer.dcm.kp=nan"}),
            "command line: key 'stabilizer.dcm.kp': expected a finite number, got 'nan'");
  EXPECT_EQ(loadError(kAirbus, {"stabilizer.dcm.kp="}),
            "command line: key 'stabilizer.dcm.kp': expected a finite number, got nothing");
  EXPECT_EQ(loadError(kAirbus, {"gait.num_flat_steps=2.5"}),
            "command line: key 'gait.num_flat_steps': expected an integer, got '2.5'");
}

// Every bad value that parses is refused at load with its exact message: the domains of the field
// lists, names against the model, and the cross-field rules (each naming the key to change).
TEST(ExperimentConfig, BadInputsAreRefusedAtLoadWithTheirMessage) {
  const std::string urdf = kRoot + "/assets/hrp4/hrp4.urdf";
  struct Case {
    std::vector<std::string> overrides;
    std::string message;
  };
  const std::vector<Case> cases = {
      // Domains from the field lists, gains bounded by plausibility.
      {{"stabilizer.dcm.kp=1e308"}, "command line: key 'stabilizer.dcm.kp': expected a number in [0, 500] 1/s, got 1e+308"},
      {{"stabilizer.dcm.kp=-1"}, "command line: key 'stabilizer.dcm.kp': expected a number in [0, 500] 1/s, got -1"},
      {{"stabilizer.admittance.com_y=-10"},
       "command line: key 'stabilizer.admittance.com_y': expected a number in [0, 2000] 1/s^2, got -10"},
      {{"stabilizer.admittance.cop_x=5"},
       "command line: key 'stabilizer.admittance.cop_x': expected a number in [0, 1] rad/(N·m·s), got 5"},
      {{"stabilizer.dcm.integrator_time_s=0"},
       "command line: key 'stabilizer.dcm.integrator_time_s': expected a number in (0, 10000] s, got 0"},
      {{"stabilizer.ik.com_weight=1e300"},
       "command line: key 'stabilizer.ik.com_weight': expected a number in [0, 1e+08], got 1e+300"},
      {{"stabilizer.ik.ik_velocity_limit_ratio=0"},
       "command line: key 'stabilizer.ik.ik_velocity_limit_ratio': expected a number in (0, 1], got 0"},
      {{"stabilizer.ik.ik_regularization_weight=0"},
       "command line: key 'stabilizer.ik.ik_regularization_weight': expected a number in (0, 1], got 0"},
      {{"stabilizer.mpc.mpc_horizon_steps=1"},
       "command line: key 'stabilizer.mpc.mpc_horizon_steps': expected an integer in [2, 1000], got 1"},
      {{"scene.step_height_m=0.9"}, "command line: key 'scene.step_height_m': expected a number in [0, 0.5] m, got 0.9"},
      {{"scene.num_steps=101"}, "command line: key 'scene.num_steps': expected an integer in [0, 100], got 101"},
      {{"simulation.servo_position_gain=2"},
       "command line: key 'simulation.servo_position_gain': expected a number in (0, 1], got 2"},
      {{"simulation.force_noise_n=-1"}, "command line: key 'simulation.force_noise_n': expected a number in [0, 1000] N, got -1"},
      {{"gait.footsteps=spiral"}, "command line: key 'gait.footsteps': expected 'stairs', 'flat' or 'stand', got spiral"},
      // Names against the model.
      {{"stabilizer.ik.ik_chest_frame=chest"},
       "command line: key 'stabilizer.ik.ik_chest_frame': expected a frame (link) of " + urdf + ", got 'chest'"},
      {{"stabilizer.ik.ik_left_foot_frame=l_sol"},
       "command line: key 'stabilizer.ik.ik_left_foot_frame': expected a frame (link) of " + urdf + ", got 'l_sol'"},
      {{"robot.locked_joints=[NECK_Y, NECK_Q]"},
       "command line: key 'robot.locked_joints': expected joints of " + urdf + ", got 'NECK_Q'"},
      {{"robot.locked_joints=[NECK_Y, NECK_P, NECK_Y]"},
       "command line: key 'robot.locked_joints': expected each joint once, got 'NECK_Y' twice"},
      // Physical sense: the rise the swing must clear (named by the more specific source), the
      // CoM height the legs reach, the timing of a swing, the physics step, the foot pressure.
      {{"scene.step_height_m=0.3", "gait.swing_height_m=0.24"},
       "command line: key 'gait.swing_height_m': expected a swing apex above the largest rise of a swing (0.3 m), got "
       "0.24"},
      {{"gait.swing_height_m=0.15"},
       "command line: key 'gait.swing_height_m': expected a swing apex above the largest rise of a swing (0.185 m), got "
       "0.15"},
      {{"gait.stair_mode=one_foot_per_tread", "gait.swing_height_m=0.3"},
       "command line: key 'gait.swing_height_m': expected a swing apex above the largest rise of a swing (0.37 m), got "
       "0.3"},
      {{"gait.com_height_m=0.9"},
       "command line: key 'gait.com_height_m': expected a CoM height the legs reach: below 0.8126 m (the model's CoM "
       "above its soles with straight legs), got 0.9"},
      {{"gait.single_support_s=0.5"},
       "command line: key 'gait.single_support_s': expected a single support longer than takeoff_duration_s + "
       "landing_duration_s (0.52 s), got 0.5"},
      {{"gait.takeoff_duration_s=1.3"},
       "command line: key 'gait.takeoff_duration_s': expected takeoff_duration_s + landing_duration_s < "
       "single_support_s (1.4 s), got 1.3 + 0.1"},
      {{"simulation.control_period_s=0.0055", "scene.physics_rate_hz=1000"},  // unset, the rate is derived to fit
       "command line: key 'simulation.control_period_s': expected a period in (0, 0.1] s that is a whole number of "
       "physics steps (1 / scene.physics_rate_hz = 0.001 s), got 0.0055"},
      {{"stabilizer.wrench.min_pressure_n=200"},
       "command line: key 'stabilizer.wrench.min_pressure_n': expected a minimum foot pressure below half the robot's "
       "weight (186.7 N), got 200"},
      // A removed key and a repeated override.
      {{"stabilizer.ik.ik_dt_s=0.005"}, "command line: unknown key 'stabilizer.ik.ik_dt_s' (keys under 'stabilizer.ik': "
                                        "contact_weight, foot_contact_stiffness, foot_contact_damping, "
                                        "support_foot_linear_stiffness, com_weight, com_stiffness_xy, com_stiffness_z, "
                                        "com_joints, swing_foot_weight, swing_foot_stiffness, chest_weight, "
                                        "chest_stiffness, pelvis_weight, pelvis_stiffness, posture_weight, "
                                        "posture_stiffness, ik_regularization_weight, ik_joint_limit_margin_rad, "
                                        "ik_velocity_limit_ratio, ik_left_foot_frame, ik_right_foot_frame, ik_chest_frame)"},
      {{"stabilizer.dcm.kp=8", "stabilizer.dcm.kp=9"},
       "command line: key 'stabilizer.dcm.kp' given twice ('stabilizer.dcm.kp=8', 'stabilizer.dcm.kp=9'): expected "
       "each key once"},
      {{"gait.footsteps=stairs", "scene.file=assets/scenes/flat.yaml"},
       "command line: key 'gait.footsteps': expected 'flat' or 'stand' on a scene without stairs (scene.num_steps = 0), "
       "got stairs"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.overrides.front());
    EXPECT_EQ(loadError(kAirbus, c.overrides), c.message);
  }
}

// Bad values in files name the file that set them: the experiment, an inline scene, a scene file.
TEST(ExperimentConfig, BadValuesInFilesNameTheFile) {
  const std::string dir = scratchDir();
  const std::string gain = writeFile(dir, "e.yaml", "scene: assets/scenes/flat.yaml\ngait: {footsteps: flat}\n"
                                                    "stabilizer:\n  dcm:\n    ki: -2\n");
  EXPECT_EQ(loadError(gain), gain + ": key 'stabilizer.dcm.ki': expected a number in [0, 500] 1/s, got -2");
  const std::string inline_scene = writeFile(dir, "i.yaml", "scene:\n  file: assets/scenes/airbus-staircase.yaml\n"
                                                            "  friction: -1\n");
  EXPECT_EQ(loadError(inline_scene), inline_scene + ": key 'scene.friction': expected a number in (0, 2], got -1");
  writeFile(dir, "steep.yaml", "num_steps: 2\nstep_height_m: 0.3\n");
  const std::string steep = writeFile(dir, "s.yaml", "scene: steep.yaml\ngait:\n  swing_height_m: 0.24\n");
  EXPECT_EQ(loadError(steep), steep + ": key 'gait.swing_height_m': expected a swing apex above the largest rise of a "
                                      "swing (0.3 m), got 0.24")
      << "the experiment's apex is more specific than the scene file's rise (a default one is derived)";
  const std::string stairs_on_flat = writeFile(dir, "f.yaml", "scene: assets/scenes/flat.yaml\n");
  EXPECT_EQ(loadError(stairs_on_flat), stairs_on_flat + ": key 'gait.footsteps': expected 'flat' or 'stand' on a "
                                                        "scene without stairs (scene.num_steps = 0), got stairs");
  EXPECT_EQ(loadError(kFlat, {"gait.footsteps=stairs"}),
            "command line: key 'gait.footsteps': expected 'flat' or 'stand' on a scene without stairs (scene.num_steps = "
            "0), got stairs");
}

// yaml-cpp keeps the first of two equal keys: both the experiment and its scene file refuse them.
TEST(ExperimentConfig, DuplicateYamlKeysAreErrors) {
  const std::string dir = scratchDir();
  const std::string gains = writeFile(dir, "e.yaml", "stabilizer:\n  dcm:\n    kp: 3\n    ki: 1\n    kp: 4\n");
  EXPECT_EQ(loadError(gains), gains + ": key 'stabilizer.dcm.kp' given twice (lines 3 and 5): expected each key once");
  const std::string sections = writeFile(dir, "s.yaml", "gait: {}\nname: a\ngait: {}\n");
  EXPECT_EQ(loadError(sections), sections + ": key 'gait' given twice (lines 1 and 3): expected each key once");
  const std::string scene = writeFile(dir, "scene.yaml", "num_steps: 2\nnum_steps: 3\n");
  const std::string uses = writeFile(dir, "u.yaml", "scene: scene.yaml\n");
  EXPECT_EQ(loadError(uses), scene + ": key 'scene.num_steps' given twice (lines 1 and 2): expected each key once");
}

// A file with only a name runs the defaults: the paper's gains on the paper's staircase.
TEST(ExperimentConfig, ANameAloneIsThePapersStaircase) {
  const std::string path = writeFile(scratchDir(), "n.yaml", "name: just-a-name\n");
  const ExperimentConfig c = loadExperiment(path);
  EXPECT_EQ(c.name, "just-a-name");
  EXPECT_EQ(c.gait.footsteps, "stairs");
  // The default scene is the Airbus staircase file, key for key.
  std::vector<std::pair<std::string, std::string>> mine, airbus;
  for (const auto& p : flattenedParameters(c))
    if (p.first.rfind("scene.", 0) == 0) mine.push_back(p);
  for (const auto& p : flattenedParameters(loadExperiment(kAirbus)))
    if (p.first.rfind("scene.", 0) == 0) airbus.push_back(p);
  EXPECT_EQ(mine, airbus);
  EXPECT_EQ(mine.size(), 16u);  // 11 geometry, Bullet and rate keys; engine and the 4 mujoco_* keys
}

// The field lists describe every leaf: a unit (or none for names), a doc line, and a domain that
// holds the default; gains and weights have a finite plausibility bound.
TEST(ExperimentConfig, EveryLeafHasUnitDocAndADomainHoldingItsDefault) {
  ExperimentConfig defaults;
  int leaves = 0;
  visitLeaves(defaults, "", [&](const std::string& key, const auto& value, const FieldInfo& info) {
    using T = std::decay_t<decltype(value)>;
    SCOPED_TRACE(key);
    ++leaves;
    EXPECT_GT(std::string(info.doc).size(), 10u);
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      EXPECT_STRNE(info.unit, "") << "numbers carry a unit ('1' when dimensionless)";
      EXPECT_EQ(domainViolation(value, info), "");
      if (info.domain.kind == Domain::Kind::Interval) {
        EXPECT_TRUE(std::isfinite(info.domain.max)) << "every number has a plausibility bound";
        EXPECT_TRUE(std::isfinite(info.domain.min));
      }
    } else if constexpr (std::is_same_v<T, std::string>) {
      EXPECT_EQ(domainViolation(value, info), "");
      EXPECT_NE(info.domain.kind, Domain::Kind::Interval);
    }
  });
  EXPECT_EQ(leaves + 1, static_cast<int>(experimentKeys().size()));
  EXPECT_NO_THROW(checkDomains(defaults, "", [](const std::string&) { return std::string("defaults"); }));
}

TEST(ExperimentConfig, MissingFilesAreErrors) {
  const std::string dir = scratchDir();
  EXPECT_EQ(loadError(dir + "/nope.yaml"), dir + "/nope.yaml: cannot open file (expected a YAML file)");
  const std::string path = writeFile(dir, "e.yaml", "scene: missing-scene.yaml\n");
  EXPECT_EQ(loadError(path), "" + path + ": key 'scene.file': cannot open '" + dir +
                                 "/missing-scene.yaml' (expected a YAML file of scene keys)");
  EXPECT_EQ(loadError(kAirbus, {"robot.urdf=/nonexistent/robot.urdf"}),
            "command line: key 'robot.urdf': cannot open '/nonexistent/robot.urdf' (expected a URDF file: the robot "
            "model of the controller and of the simulation)");
  const std::string broken = writeFile(dir, "broken.yaml", "stabilizer: [1, 2\n");
  EXPECT_EQ(loadError(broken).rfind(broken + ": malformed YAML at line", 0), 0u) << loadError(broken);
}

// An alias bomb: nine aliases of the line above on each line, 9^9 scalars once expanded.
std::string aliasBomb() {
  std::string text = "name: bomb\nx0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (int i = 1; i <= 9; ++i) {
    const std::string prev = "*a" + std::to_string(i - 1);
    text += "x" + std::to_string(i) + ": &a" + std::to_string(i) + " [" + prev;
    for (int k = 1; k < 9; ++k) text += ", " + prev;
    text += "]\n";
  }
  return text;
}

// Experiment and scene files are parsed within bounds (BoundedYaml.h), refused before any node is
// built or walked: before, the alias bomb ran for minutes at 100 % CPU.
TEST(ExperimentConfig, YamlBeyondItsBoundsIsRefusedByName) {
  const std::string dir = scratchDir();
  const std::string bomb = writeFile(dir, "bomb.yaml", aliasBomb());
  EXPECT_EQ(loadError(bomb), bomb + ": more than 200000 YAML nodes, aliases expanded (expected at most 200000) at line 7");
  std::string deep_text = "name: deep\nstabilizer: ";
  for (int i = 0; i < 40; ++i) deep_text += "[";
  const std::string deep = writeFile(dir, "deep.yaml", deep_text + std::string(40, ']') + "\n");
  EXPECT_EQ(loadError(deep), deep + ": YAML nested deeper than 32 levels, aliases expanded (expected at most 32) at line 2");
  const std::string deep_alias = writeFile(dir, "deep-alias.yaml", "name: x\na: &a [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]\nb: [[[[*a]]]]\n");
  EXPECT_EQ(loadError(deep_alias),
            deep_alias + ": YAML nested deeper than 32 levels, aliases expanded (expected at most 32) at line 3");
  const std::string two = writeFile(dir, "two.yaml", "name: first\n---\nname: second\n");
  EXPECT_EQ(loadError(two), two + ": a second YAML document (expected one document; '---' starts another) at line 2");
  const std::string cycle = writeFile(dir, "cycle.yaml", "name: x\nsweep: &s {parameters: *s}\n");
  EXPECT_EQ(loadError(cycle), cycle + ": alias *s inside its own anchor (expected no alias cycle) at line 2");
  const std::string big = writeFile(dir, "big.yaml", "name: big\n#" + std::string(size_t{16} << 20, 'x') + "\n");
  EXPECT_EQ(loadError(big), big + ": file of 16777228 bytes (expected a YAML file of at most 16777216 bytes (16 MiB))");
  // Within the bounds: aliases, and a document end marker, load as before.
  const std::string fine = writeFile(dir, "fine.yaml", "name: fine\nstabilizer:\n  dcm: &g {kp: 3}\n...\n");
  EXPECT_EQ(loadError(fine), "");
  // A scene file is bounded too, and an override's value.
  const std::string scene = writeFile(dir, "scene.yaml", aliasBomb().substr(11));
  const std::string uses = writeFile(dir, "uses.yaml", "scene: scene.yaml\n");
  EXPECT_EQ(loadError(uses), scene + ": more than 200000 YAML nodes, aliases expanded (expected at most 200000) at line 6");
  EXPECT_EQ(loadError(kFlat, {"robot.locked_joints=[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[a]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]"}),
            "command line: key 'robot.locked_joints': YAML nested deeper than 32 levels, aliases expanded (expected at "
            "most 32) at line 1");
}

// Config lists are refused by their length before they are built.
TEST(ExperimentConfig, LongConfigListsAreRefusedBeforeBuilding) {
  const std::string dir = scratchDir();
  std::string pushes = "name: pushes\nsimulation:\n  plant:\n    pushes: [";
  for (int i = 0; i < 1001; ++i) pushes += std::string(i ? ", " : "") + "{}";
  const std::string path = writeFile(dir, "pushes.yaml", pushes + "]\n");
  EXPECT_EQ(loadError(path), path + ": key 'simulation.plant.pushes': expected a list of at most 1000 items, got 1001");
  std::string joints = "[";
  for (int i = 0; i < 1001; ++i) joints += std::string(i ? ", " : "") + "NECK_Y";
  EXPECT_EQ(loadError(kFlat, {"robot.locked_joints=" + joints + "]"}),
            "command line: key 'robot.locked_joints': expected a list of at most 1000 items, got 1001");
  EXPECT_EQ(loadError(kFlat, {"simulation.plant.pushes.1000.time_s=1"}).rfind(
                "command line: unknown key 'simulation.plant.pushes.1000.time_s'", 0),
            0u);
}

// -0 and 0 are one value: the same resolved config, so the same hash.
TEST(ExperimentConfig, NegativeZeroIsZero) {
  const std::string zero = resolvedConfigJson(loadExperiment(kFlat, {"stabilizer.admittance.com_x=0"}));
  EXPECT_EQ(resolvedConfigJson(loadExperiment(kFlat, {"stabilizer.admittance.com_x=-0"})), zero);
  EXPECT_EQ(resolvedConfigJson(loadExperiment(kFlat, {"stabilizer.admittance.com_x=-0.0"})), zero);
  ExperimentConfig c = loadExperiment(kFlat);
  setParameter(c, parameterIndex("stabilizer.admittance.com_x"), "stabilizer.admittance.com_x", "-0");
  EXPECT_FALSE(std::signbit(c.stabilizer.admittance.com_x));
}

// An experiment's name is one printable line: it keys the database and heads printouts.
TEST(ExperimentConfig, NamesAreOnePrintableLine) {
  const std::string dir = scratchDir();
  for (const auto& [text, shown] : std::vector<std::pair<std::string, std::string>>{
           {"name: ''\n", "\"\""}, {"name: \"a\\nb\"\n", "\"a\\nb\""}, {"name: \"tab\\there\"\n", "\"tab\\there\""},
           {"name: \"  \"\n", "\"  \""}, {"name: \"bell\\a\"\n", "\"bell\\u0007\""}}) {
    const std::string path = writeFile(dir, "n.yaml", text);
    EXPECT_EQ(loadError(path), path + ": key 'name': expected one printable line naming the experiment (no control "
                                      "characters, not blank), got " + shown)
        << text;
  }
  EXPECT_EQ(loadError(writeFile(dir, "ok.yaml", "name: \"Stufen, 18,5 cm — Versuch 1\"\n")), "");
}

// The lowest CoM height at which HRP-4 stands on the flat start of a plan, to 1 mm (rounded up):
// measured by bisection of placeAtPlanStart, the placement a run starts with.
const std::string kLowestComHeight = "0.558";

// A CoM height the legs cannot bend down to is refused at load (so by `sweep --dry-run`), with the
// lowest height that stands: before, each run of a sweep failed blaming the URDF.
TEST(ExperimentConfig, ACoMHeightTheRobotCannotStandAtIsRefused) {
  const std::string urdf = kRoot + "/assets/hrp4/hrp4.urdf";
  const std::string message = loadError(kFlat, {"gait.com_height_m=0.2"});
  EXPECT_EQ(message, "command line: key 'gait.com_height_m': expected a CoM height at which the model stands on the "
                     "plan's first two footsteps (at least " + kLowestComHeight + " m, within the joint limits of " +
                         urdf + "), got 0.2");
  EXPECT_EQ(loadError(kFlat, {"gait.com_height_m=" + kLowestComHeight}), "") << "the height printed stands";
  EXPECT_EQ(loadError(kAirbus, {"gait.com_height_m=0.5"}).rfind("command line: key 'gait.com_height_m': expected", 0), 0u);
}

// HRP-4's URDF with the knee's limits swapped is the URDF's error, naming the joint and the file
// (it was reported as a half-sitting angle outside [2.176, 0.0122]).
TEST(ExperimentConfig, SwappedJointLimitsAreTheUrdfsError) {
  std::ifstream in(kRoot + "/assets/hrp4/hrp4.urdf");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string limits = R"(lower="0.0122173045555556" upper="2.17642554011111")";
  ASSERT_NE(text.find(limits), std::string::npos);
  text.replace(text.find(limits), limits.size(), R"(lower="2.17642554011111" upper="0.0122173045555556")");
  const std::string urdf = writeFile(scratchDir(), "swapped.urdf", text);
  EXPECT_EQ(loadError(kFlat, {"robot.urdf=" + urdf}),
            "command line: key 'robot.urdf': expected a robot model (" + urdf +
                ": joint 'R_KNEE_P': <limit> lower 2.17643 > upper 0.0122173 rad (expected lower <= upper))");
}

TEST(ExperimentConfig, ASceneFileIsNotAnExperiment) {
  const std::string scene = kRoot + "/assets/scenes/airbus-staircase.yaml";
  EXPECT_EQ(loadError(scene), scene + ": not an experiment file: top-level key 'num_steps' is not a section "
                                      "(expected sections: name, robot, scene, gait, stabilizer, simulation, sweep, tune)");
  const std::string dir = scratchDir();
  const std::string list = writeFile(dir, "list.yaml", "- 1\n- 2\n");
  EXPECT_EQ(loadError(list), list + ": expected an experiment: a map of sections (name, robot, scene, gait, stabilizer, "
                                    "simulation, sweep, tune), got a list");
}

// Every double leaf, read back from the JSON text (yaml-cpp parses JSON flow maps), equals the
// config's value bit for bit; integers, strings and enums come back equal too.
TEST(ExperimentConfig, ResolvedConfigJsonRoundTripsNumbers) {
  ExperimentConfig c = loadExperiment(
      kAirbus, {"stabilizer.dcm.kp=0.30000000000000004", "stabilizer.admittance.dfz=1.2345678901234567e-7",
                "scene.friction=0.1", "robot.locked_joints=[NECK_Y, NECK_P]"});
  const std::string json = resolvedConfigJson(c);
  EXPECT_EQ(json.find('\n'), std::string::npos);
  EXPECT_NE(json.find("\"stabilizer.dcm.kp\": 0.30000000000000004"), std::string::npos) << json;
  const YAML::Node parsed = YAML::Load(json);
  ASSERT_TRUE(parsed.IsMap());
  size_t leaves = 0;
  visitLeaves(c, "", [&](const std::string& key, const auto& value, const FieldInfo&) {
    using T = std::decay_t<decltype(value)>;
    SCOPED_TRACE(key);
    ASSERT_TRUE(parsed[key]);
    ++leaves;
    if constexpr (NamedEnum<T>) EXPECT_EQ(parsed[key].as<std::string>(), toString(value));
    else EXPECT_EQ(parsed[key].as<T>(), value);
  });
  EXPECT_EQ(parsed.size(), leaves);
  EXPECT_EQ(c.stabilizer.dcm.kp, 0.1 + 0.2);
}

TEST(ExperimentConfig, ResolvedConfigJsonIsDeterministic) {
  const std::string a = resolvedConfigJson(loadExperiment(kAirbus, {"stabilizer.dcm.kp=8"}));
  const std::string b = resolvedConfigJson(loadExperiment(kAirbus, {"stabilizer.dcm.kp=8"}));
  const std::string c = resolvedConfigJson(loadExperiment(kAirbus, {"stabilizer.dcm.kp=8.000001"}));
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(a.rfind("{\"robot.urdf\": ", 0), 0u) << "visit order: robot first";
}

// Each flattened text, fed back as an override, reproduces the same config.
TEST(ExperimentConfig, FlattenedParametersAreValidOverrides) {
  const ExperimentConfig original = loadExperiment(kFig4, {"robot.locked_joints=[NECK_Y, NECK_P]",
                                                           "gait.first_swing_foot=left", "simulation.seed=7"});
  std::vector<std::string> overrides;
  for (const auto& [key, text] : flattenedParameters(original)) overrides.push_back(key + "=" + text);
  const ExperimentConfig again = loadExperiment(kAirbus, overrides);
  EXPECT_EQ(resolvedConfigJson(again), resolvedConfigJson(original));
  EXPECT_EQ(again.gait.plan.first_swing_foot, Foot::kLeft);
  const std::vector<std::string> keys = experimentKeys();
  EXPECT_EQ(keys.size(), flattenedParameters(original).size() + 1);  // + scene.file
}

// docs/keys.md's tables are `stairlab keys --markdown`: one row per key, none written by hand.
TEST(ExperimentConfig, DocKeyTablesAreTheFieldLists) {
  testing::internal::CaptureStdout();
  ASSERT_EQ(runKeysCommand(true), 0);
  const std::string tables = testing::internal::GetCapturedStdout();
  std::ifstream in(kRoot + "/docs/keys.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(doc.find(tables), std::string::npos) << "docs/keys.md: regenerate with scripts/doc_tables.py";
  size_t rows = 0;
  for (size_t at = tables.find("\n| `"); at != std::string::npos; at = tables.find("\n| `", at + 1)) ++rows;
  // Every parameter (scene.file aside), then every key of the sweep: and tune: sections.
  size_t section_keys = 0;
  SweepSection sweep;
  visitLeaves(sweep, "sweep", [&](const std::string&, const auto&, const FieldInfo&) { ++section_keys; });
  TuneSection tune;
  visitLeaves(tune, "tune", [&](const std::string&, const auto&, const FieldInfo&) { ++section_keys; });
  EXPECT_EQ(section_keys, 17u);  // tune.objective.push_limit.* included
  EXPECT_EQ(rows + 1, experimentKeys().size() + section_keys);  // + scene.file
  for (const char* key : {"`sweep.*`", "| `mode` |", "| `replicates` |", "`tune.*`", "| `objective.metric` |", "| `budget` |", "| `objective.push_limit.max_impulse_ns` |"})
    EXPECT_NE(tables.find(key), std::string::npos) << key;
}

}  // namespace
}  // namespace stairlab
