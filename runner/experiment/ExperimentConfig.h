// An experiment: robot, scene, gait, every stabilizer gain, simulation settings and an optional
// sweep, read from a YAML file (experiments/*.yaml) and command-line overrides `section.key=value`.
// The resolved config is flattened to dotted keys for result files and sweep hashes.
//
// File layout (every section optional; absent keys keep the paper's defaults):
//   name: fig4                    # defaults to the file's stem
//   robot:      {urdf, half_sitting, locked_joints: [joint, ...]}
//   scene:      assets/scenes/airbus-staircase.yaml          # a scene file, or
//   scene:      {file: assets/scenes/flat.yaml, friction: 0.5}  # a map: optional file, then keys
//   gait:       flat keys of GaitSection (footsteps, single_support_s, swing_height_m, ...)
//   stabilizer: {dcm: {kp, ...}, admittance: {...}, wrench: {...}, mpc: {...}}
//   simulation: {control_period_s, duration_s, seed, servo_*, *_noise_*, noise_seed}
//   sweep:      opaque here; read by the sweep runner
//   tune:       opaque here; read by `stairlab tune` (runner/tune/TuneSpec.h)
// Scene keys apply in this order: defaults, the scene file, the inline keys, `scene.*` overrides
// (`scene.file=...` on the command line replaces the file before its keys are read).
// Relative paths (robot.urdf, robot.half_sitting, scene file) resolve against the experiment
// file's directory, or the current directory when given on the command line; one starting with
// "assets/" that is not there resolves against stairlab's data root (runner/common/DataRoot.h:
// the checkout or the installed share folder). Stored paths are absolute.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "runner/config/PlantConfig.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/config/SceneConfig.h"
#include "stabilizer/StabilizerConfig.h"

namespace stairlab {

struct RobotSection {
  std::string urdf = defaultUrdfPath();
  std::string half_sitting = defaultHalfSittingPath();  // YAML map joint name -> angle [rad]
  std::vector<std::string> locked_joints;               // joints held at half-sitting
};

template <class V>
void visitFields(RobotSection& c, V&& v) {
  v("urdf", c.urdf, FieldInfo{"", filePath(), "a URDF file: the robot model of the controller and of the simulation"});
  v("half_sitting", c.half_sitting, FieldInfo{"", filePath(), "a YAML map joint name -> angle [rad]: the start posture"});
  v("locked_joints", c.locked_joints, FieldInfo{"", jointNames(), "joints held at half-sitting (e.g. arms and neck)"});
}

struct SimulationConfig {
  double control_period_s = 0.005;  // HRP-4's control loop (controller-facts); a multiple of the physics step
  double duration_s = 0.0;          // simulated time [s]; 0 = plan duration + 2 s
  unsigned seed = 0;                // run seed, stored with every run
  ServoConfig servo;                // flat keys: simulation.servo_position_gain, ...
  SensorNoiseConfig noise;          // flat keys: simulation.encoder_noise_rad, ..., noise_seed
  PlantConfig plant;                // simulation.plant.model, simulation.plant.ankle.*, ...
};

template <class V>
void visitFields(SimulationConfig& c, V&& v) {
  v("control_period_s", c.control_period_s,
    FieldInfo{"s", positive(0.1), "control period, a whole number of physics steps (IK integration step too)"});
  v("duration_s", c.duration_s, FieldInfo{"s", nonNegative(3600.0), "simulated time; 0: plan duration + 2 s"});
  v("seed", c.seed, FieldInfo{"1", anyValue(), "run seed, stored with every run"});
  visitFields(c.servo, v);
  visitFields(c.noise, v);
  v("plant", c.plant);
}

struct ExperimentConfig {
  std::string source;      // path of the experiment file as given
  std::string name;        // `name:` or the file's stem
  RobotSection robot;
  std::string scene_file;  // absolute path of the scene file; empty when the scene is inline only
  SceneConfig scene;
  GaitSection gait;
  StabilizerConfig stabilizer;
  SimulationConfig simulation;
  YAML::Node sweep;        // the `sweep:` section as written (null when absent)
  std::string sweep_text;  // the same, emitted as YAML text (empty when absent)
  YAML::Node tune;         // the `tune:` section as written (null when absent)
  // What loadExperiment derived from the scene (SceneDerivation.h), one line each; the values are
  // in the leaves.
  std::vector<std::string> derived;
};

// The sections whose leaves are parameters (name, scene_file and sweep are not).
template <class V>
void visitFields(ExperimentConfig& c, V&& v) {
  v("robot", c.robot);
  v("scene", c.scene);
  v("gait", c.gait);
  v("stabilizer", c.stabilizer);
  v("simulation", c.simulation);
}

// Reads `path`, applies `overrides` ("section.key=value", value parsed as a YAML scalar of the
// field's type; a key given twice is an error), resolves paths and validates the result
// (validateExperiment: domains, names against the model, cross-field rules). Throws
// YamlConfigError with one line "SOURCE: key 'a.b': expected ..." where SOURCE is the file that set
// the value (or "command line").
ExperimentConfig loadExperiment(const std::string& path, const std::vector<std::string>& overrides = {});

// Every parameter leaf as one line of flat JSON {"robot.urdf": "...", "stabilizer.dcm.kp": 5, ...}
// in visit order; numbers round-trip exactly. Identical configs give identical text.
std::string resolvedConfigJson(const ExperimentConfig& config);

// The same leaves as (dotted key, text) pairs; each text is accepted back as an override value.
std::vector<std::pair<std::string, std::string>> flattenedParameters(const ExperimentConfig& config);

// Dotted keys accepted as overrides: every parameter leaf, plus "scene.file".
std::vector<std::string> experimentKeys();

// Sweeps set a few leaves of one resolved config per point instead of loading the file again:
// the position of `key` among the parameter leaves (visitLeaves order), or -1 ("scene.file", unknown).
int parameterIndex(const std::string& key);
// A setter copying leaf `index` of `from` (a config loadExperiment resolved) into another config.
std::function<void(ExperimentConfig&)> parameterCopier(const ExperimentConfig& from, int index);
// Sets leaf `index` from override text as loadExperiment parses it (a YAML scalar of the leaf's type,
// paths not resolved) and checks its domain. Throws YamlConfigError "command line: key 'K': ...".
void setParameter(ExperimentConfig& config, int index, const std::string& key, const std::string& text);

}  // namespace stairlab
