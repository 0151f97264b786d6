#include "runner/sim/ClosedLoop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <optional>
#include <stdexcept>

#include "runner/config/StairPush.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/sim/FallDetector.h"
#include "runner/sim/MetricsAccumulator.h"
#include "runner/sim/TraceWriter.h"
#include "stabilizer/StancePosture.h"
#include "stabilizer/WalkingController.h"
#include "stabilizer/WalkingPlan.h"

namespace stairlab {
namespace {

using Clock = std::chrono::steady_clock;

// Start: half-sitting with the soles on the plan's first two contacts, CoM over their middle at
// the pattern's height.
Configuration startConfiguration(const RobotModel& model, const Eigen::VectorXd& half_sitting, const FootstepPlan& plan,
                                 const ClosedLoopSetup& setup) {
  Configuration q0(model);
  const StanceResult stance = placeAtPlanStart(model, half_sitting, plan, setup.gait.plan.com_height_m, q0);
  if (!stance.converged)
    throw std::runtime_error(setup.urdf_path + ": cannot place the robot at the plan's start (residual " +
                             std::to_string(stance.residual) + ")");
  return q0;
}

// The closed loop's fixed parts, shared by runClosedLoop and recordControllerInputs: the
// controller's model, posture and plan, the start configuration, and the world and the controller,
// both reset to that start. Not copyable: the controller refers to the model and the plan.
struct LoopRig {
  explicit LoopRig(const ClosedLoopSetup& setup)
      : locked(halfSittingAngles(setup.locked_joints, setup.half_sitting_path)),
        model(loadRobotModel(setup.urdf_path, RobotModelOptions{{}, locked})),
        half_sitting(loadHalfSitting(model, setup.half_sitting_path)),
        plan(makeWalkingPlan(setup.scene, setup.gait)),
        stair_push(resolveStairPush(setup.plant.stair_push, plan)),
        q0(startConfiguration(model, half_sitting, plan, setup)),
        world_ptr(makeSimWorld(setup.urdf_path, setup.scene, setup.noise, setup.servo, locked, setup.plant)),
        world(*world_ptr),
        controller(model, plan, half_sitting, setup.gait, setup.stabilizer, setup.control_period_s),
        physics_per_control(std::max(1, static_cast<int>(std::lround(setup.control_period_s / world.physicsStep())))) {
    world.reset(q0);
    std::vector<Push> pushes = setup.plant.pushes;
    if (stair_push) pushes.push_back(*stair_push);
    world.setPushes(pushes);
    controller.setCalibratedGyroBias(world.calibratedGyroBias(setup.control_period_s));
    controller.reset(q0);
  }
  LoopRig(const LoopRig&) = delete;
  LoopRig& operator=(const LoopRig&) = delete;

  const std::vector<std::pair<std::string, double>> locked;
  const RobotModel model;
  const Eigen::VectorXd half_sitting;
  const FootstepPlan plan;
  const std::optional<Push> stair_push;  // simulation.plant.push_*, resolved on the plan
  const Configuration q0;
  const std::unique_ptr<SimWorld> world_ptr;
  SimWorld& world;
  WalkingController controller;
  const int physics_per_control;
};

void readSensors(const SensorReadings& s, ControllerInput& input) {
  input.joint_positions_rad = s.joint_positions_rad;
  input.imu_orientation_W = s.imu_orientation_W;
  input.imu_angular_velocity = s.imu_angular_velocity;
  input.imu_linear_acceleration = s.imu_linear_acceleration;
  input.left_ankle_wrench = s.left_ankle_wrench;
  input.right_ankle_wrench = s.right_ankle_wrench;
}

// Counts the physics steps that apply the gait-placed push (the world applies a push on each step
// whose start time it covers), for the impulse the run actually received.
struct PushStepCounter {
  const std::optional<Push>& push;
  int steps = 0;
  void beforeStep(double t_s) {
    if (push && push->activeAt(t_s)) ++steps;
  }
};

// The servos interpolate each new target linearly over the control period (1 kHz servo loop):
// physics_per_control physics steps from `previous_targets` to `targets`, each one's wall time
// appended to `physics_ms`. `previous_targets` becomes `targets`; `interpolated` is scratch.
void driveServos(SimWorld& world, const Eigen::VectorXd& targets, int physics_per_control,
                 Eigen::VectorXd& previous_targets, Eigen::VectorXd& interpolated, std::vector<double>& physics_ms,
                 PushStepCounter* push_steps = nullptr) {
  for (int p = 0; p < physics_per_control; ++p) {
    const double s = static_cast<double>(p + 1) / physics_per_control;
    interpolated = previous_targets + s * (targets - previous_targets);
    world.setJointTargets(interpolated);
    if (push_steps) push_steps->beforeStep(world.time());
    const auto p0 = Clock::now();
    world.step();
    physics_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - p0).count());
  }
  previous_targets = targets;
}

// CPU time of this process so far [s] (what a core-hour counts, unlike wall time on a shared machine).
double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

ClosedLoopMetrics runClosedLoop(const ClosedLoopSetup& setup) {
  const auto wall_start = Clock::now();
  LoopRig rig(setup);
  SimWorld& world = rig.world;
  WalkingController& controller = rig.controller;
  const double duration = setup.duration_s > 0.0 ? setup.duration_s : rig.plan.duration_s() + kRunTailS;
  const int control_steps = static_cast<int>(std::lround(duration / setup.control_period_s));

  std::unique_ptr<TraceWriter> trace;
  TraceRow row;
  if (!setup.trace_path.empty()) {
    std::vector<std::string> joints;
    for (const auto& j : rig.model.joints) joints.push_back(j.name);
    trace = std::make_unique<TraceWriter>(setup.trace_path, joints);
    row.tau_nm.setZero(rig.model.numJoints());
    row.q_rad.setZero(rig.model.numJoints());
  }
  Configuration truth_q(rig.model);
  const TraceSoleFrames soles = traceSoleFrames(world.simModel());
  MetricsAccumulator metrics(rig.model, rig.plan, world, setup.scene, control_steps, setup.control_period_s,
                             rig.physics_per_control);
  const FallDetector fall_detector(setup.scene);
  std::string fall_reason;
  ControllerInput input;
  input.joint_positions_rad = world.sensors().joint_positions_rad;
  Eigen::VectorXd previous_targets = rig.q0.joints_rad, interpolated = rig.q0.joints_rad;
  PushStepCounter push_steps{rig.stair_push};

  for (int k = 0; k < control_steps && fall_reason.empty(); ++k) {
    readSensors(world.sensors(), input);
    const auto t0 = Clock::now();
    const Eigen::VectorXd& targets = controller.step(input);
    const double cycle_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    driveServos(world, targets, rig.physics_per_control, previous_targets, interpolated, metrics.physicsStepTimes(),
                &push_steps);
    metrics.addCycle(cycle_ms, controller.diagnostics());
    if (trace) {
      world.readConfiguration(truth_q);
      fillTraceRow(controller.diagnostics(), world, soles, truth_q, controller.ik().configuration().base_orientation_W, row);
      trace->write(row);
    }
    fall_reason = fall_detector.fallReason(world.truth(), targets);
  }
  if (trace) trace->commit();
  const double wall_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  ClosedLoopMetrics result = metrics.finish(fall_reason, controller.diagnostics(), wall_time_s);
  if (rig.stair_push) {
    result.push_time_s = rig.stair_push->time_s;
    result.push_impulse_applied_ns = rig.stair_push->force_W().norm() * push_steps.steps * world.physicsStep();
  }
  return result;
}

ClosedLoopSetup closedLoopSetup(const ExperimentConfig& e) {
  ClosedLoopSetup s;
  s.urdf_path = e.robot.urdf;
  s.half_sitting_path = e.robot.half_sitting;
  s.locked_joints = e.robot.locked_joints;
  s.scene = e.scene;
  s.gait = e.gait;
  s.stabilizer = e.stabilizer;
  s.control_period_s = e.simulation.control_period_s;
  s.duration_s = e.simulation.duration_s;
  s.noise = e.simulation.noise;
  s.noise.noise_seed = e.simulation.noise.noise_seed ^ (e.simulation.seed * 2654435761u);
  s.servo = e.simulation.servo;
  s.plant = e.simulation.plant;
  return s;
}

ClosedLoopRecording recordControllerInputs(const ClosedLoopSetup& setup, double duration_s) {
  const double cpu_start = processCpuSeconds();
  LoopRig rig(setup);
  const double cpu_built = processCpuSeconds();
  const double duration = duration_s > 0.0 ? duration_s : rig.plan.duration_s();
  const int control_steps = static_cast<int>(std::lround(duration / setup.control_period_s));
  ClosedLoopRecording rec{rig.model, rig.half_sitting, rig.plan, rig.q0, {}, {}};
  rec.setup_cpu_s = cpu_built - cpu_start;
  rec.duration_s = control_steps * setup.control_period_s;
  rec.inputs.reserve(control_steps);
  std::vector<double> physics_ms;
  physics_ms.reserve(static_cast<size_t>(control_steps) * rig.physics_per_control);
  ControllerInput input;
  Eigen::VectorXd previous_targets = rig.q0.joints_rad, interpolated = rig.q0.joints_rad;
  for (int k = 0; k < control_steps; ++k) {
    readSensors(rig.world.sensors(), input);
    rec.inputs.push_back(input);
    const Eigen::VectorXd& targets = rig.controller.step(input);
    driveServos(rig.world, targets, rig.physics_per_control, previous_targets, interpolated, physics_ms);
  }
  rec.loop_cpu_s = processCpuSeconds() - cpu_built;
  rec.physics_step_us.reserve(physics_ms.size());
  for (double ms : physics_ms) rec.physics_step_us.push_back(1e3 * ms);
  return rec;
}

}  // namespace stairlab
