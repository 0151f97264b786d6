// One closed-loop experiment: HRP-4 in the simulated world (Bullet or MuJoCo) driven by the walking controller through its
// sensors, from half-sitting at the plan's start to the end of the plan, with every metric the
// sweeps compare. A fall ends the run as a result, never as a crash.
#pragma once

#include <string>
#include <vector>

#include "runner/sim/SimWorld.h"
#include "runner/config/ClosedLoopMetrics.h"
#include "runner/config/SceneConfig.h"
#include "stabilizer/StabilizerConfig.h"
#include "stabilizer/WalkingController.h"

namespace stairlab {

struct ClosedLoopSetup {
  std::string urdf_path;
  std::string half_sitting_path;
  std::vector<std::string> locked_joints;  // held at half-sitting, merged into their parents
  SceneConfig scene;
  GaitSection gait;
  StabilizerConfig stabilizer;
  double control_period_s = 0.005;
  double duration_s = 0.0;  // 0: the plan's duration + 2 s
  SensorNoiseConfig noise;
  ServoConfig servo;
  PlantConfig plant;        // ideal (default) or realistic plant
  std::string trace_path;   // CSV at the control rate when not empty
};

// A run's simulated time after the plan's end when its duration_s is 0 [s].
constexpr double kRunTailS = 2.0;

// Runs the experiment to its end or its fall; writes the trace when setup.trace_path is set.
// Throws std::invalid_argument / std::runtime_error when the set-up cannot run (never for a fall).
ClosedLoopMetrics runClosedLoop(const ClosedLoopSetup& setup);

// What the controller saw at each control cycle of one closed-loop run, to replay it offline
// (benchmarks): the controller's fixed inputs and the sensor readings, in order.
struct ClosedLoopRecording {
  RobotModel model;                      // the controller's model (locked joints merged)
  Eigen::VectorXd half_sitting;          // posture target [rad], model joint order
  FootstepPlan plan;
  Configuration initial;                 // what WalkingController::reset() was given
  std::vector<ControllerInput> inputs;   // one per control cycle (setup.control_period_s apart)
  std::vector<double> physics_step_us;   // wall time of every physics step [us]
  double setup_cpu_s = 0.0;              // process CPU time of building the world and controller [s]
  double loop_cpu_s = 0.0;               // process CPU time of the closed loop (all cycles) [s]
  double duration_s = 0.0;               // simulated time recorded [s]
};

// Runs the closed loop of runClosedLoop (same set-up, sensors and servos) for duration_s (<= 0:
// the plan's duration; setup.duration_s is ignored) without its metrics, trace or fall detection.
ClosedLoopRecording recordControllerInputs(const ClosedLoopSetup& setup, double duration_s);

struct ExperimentConfig;
// The closed-loop set-up of an experiment file (the sensor-noise RNG is seeded from both
// `simulation.seed` and `simulation.noise_seed`).
ClosedLoopSetup closedLoopSetup(const ExperimentConfig& experiment);

}  // namespace stairlab
