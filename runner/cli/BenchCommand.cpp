#include "runner/cli/BenchCommand.h"
#include "runner/cli/Command.h"
#include "runner/common/CommandLineNumber.h"
#include "runner/common/DataRoot.h"
#include "runner/common/Statistics.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "runner/sim/ClosedLoop.h"
#include "runner/sim/PlantBench.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/common/Json.h"
#include "runner/config/ConvergedPhysicsRate.h"
#include "runner/experiment/FieldDomains.h"
#include "runner/experiment/YamlConfig.h"
#include "stabilizer/WalkingController.h"

namespace stairlab {
namespace {

constexpr double kMaxBenchSeconds = 600.0;  // the paper's climb records in 17 s

constexpr int kRepetitions = 3;  // timed replays, after one untimed warm-up replay

// Per-cycle wall times [us] over all timed replays, each list holding the cycles it applies to.
struct CycleTimes {
  std::vector<double> ctrl_cycle;  // cycle_us of cycles without an MPC solve
  std::vector<double> wrench_qp_ds;
  std::vector<double> wrench_qp_ss;
  std::vector<double> mpc_solve;   // cycles with an MPC solve
  std::vector<double> ik;
  std::vector<double> observer;
};

// One replay of the recorded inputs through a controller built afresh (the plan's start state).
void replay(const ClosedLoopRecording& rec, const ClosedLoopSetup& setup, CycleTimes* times) {
  WalkingController controller(rec.model, rec.plan, rec.half_sitting, setup.gait, setup.stabilizer,
                               setup.control_period_s);
  controller.reset(rec.initial);
  for (const ControllerInput& input : rec.inputs) {
    controller.step(input);
    if (times == nullptr) continue;
    const ControllerDiagnostics& d = controller.diagnostics();
    if (d.mpc_solved_this_cycle) times->mpc_solve.push_back(d.mpc_solve_us);
    else times->ctrl_cycle.push_back(d.cycle_us);
    if (d.phase == PhaseKind::kSingleSupport) times->wrench_qp_ss.push_back(d.wrench_qp_us);
    else times->wrench_qp_ds.push_back(d.wrench_qp_us);
    times->ik.push_back(d.ik_us);
    times->observer.push_back(d.observer_us);
  }
}

// Runs of the whole experiment (`stairlab run`: the plan + kRunTailS) per hour of one core, from a
// recording's CPU time: its set-up plus its closed loop scaled to the run's simulated time. The
// recording skips the run's metrics and fall detection (a few per cent of a cycle).
double runsPerCoreHour(const ClosedLoopRecording& rec) {
  const double run_s = rec.plan.duration_s() + kRunTailS;
  const double run_cpu_s = rec.setup_cpu_s + rec.loop_cpu_s * run_s / rec.duration_s;
  return 3600.0 / run_cpu_s;
}

struct Row {
  const char* key;
  double value_us;
  const char* goal;
  const char* paper;
};

}  // namespace

int runBenchCommand(bool json, double seconds) {
  const std::string scene_path = dataPath("assets/scenes/airbus-staircase.yaml");
  ClosedLoopSetup setup;
  setup.urdf_path = defaultUrdfPath();
  setup.half_sitting_path = defaultHalfSittingPath();
  readYaml(loadYamlFile(scene_path, "scene"), setup.scene, scene_path, "scene");
  checkDomains(setup.scene, "scene", [&](const std::string&) { return scene_path; });
  setup.scene.physics_rate_hz = convergedPhysicsRate(setup.scene.engine, setup.plant)->rate_hz;

  // The recording's plan comes from the setup alone, so its duration is known only afterwards:
  // record the whole plan unless a shorter span is asked for.
  const ClosedLoopRecording rec = recordControllerInputs(setup, seconds > 0.0 ? seconds : 0.0);
  const int cycles = static_cast<int>(rec.inputs.size());

  CycleTimes times;
  const size_t capacity = static_cast<size_t>(cycles) * kRepetitions;
  for (auto* list : {&times.ctrl_cycle, &times.wrench_qp_ds, &times.wrench_qp_ss, &times.mpc_solve, &times.ik,
                     &times.observer})
    list->reserve(capacity);
  replay(rec, setup, nullptr);
  for (int r = 0; r < kRepetitions; ++r) replay(rec, setup, &times);
  std::vector<double> physics = rec.physics_step_us;
  ClosedLoopSetup mujoco_setup = setup;
  mujoco_setup.scene.engine = "mujoco";
  // Each engine at its default rate on this plant, as a run of the staircase would be.
  mujoco_setup.scene.physics_rate_hz = convergedPhysicsRate("mujoco", mujoco_setup.plant)->rate_hz;
  const ClosedLoopRecording mujoco_rec = recordControllerInputs(mujoco_setup, seconds > 0.0 ? seconds : 0.0);
  std::vector<double> mujoco_physics = mujoco_rec.physics_step_us;
  const double runs_bullet = runsPerCoreHour(rec), runs_mujoco = runsPerCoreHour(mujoco_rec);
  const PlantStepCost plants = measurePlantStepCost(setup.scene);

  const std::vector<Row> rows = {
      {"ctrl_cycle_median_us", quantile(times.ctrl_cycle, 0.5), "<= 100", "1000 +- 400"},
      {"ctrl_cycle_p99_us", quantile(times.ctrl_cycle, 0.99), "<= 100", ""},
      {"wrench_qp_ds_median_us", quantile(times.wrench_qp_ds, 0.5), "<= 10", "300 +- 100"},
      {"wrench_qp_ds_p99_us", quantile(times.wrench_qp_ds, 0.99), "<= 10", ""},
      {"wrench_qp_ss_median_us", quantile(times.wrench_qp_ss, 0.5), "", ""},
      {"mpc_solve_median_us", quantile(times.mpc_solve, 0.5), "<= 100", "300 +- 100"},
      {"mpc_solve_p99_us", quantile(times.mpc_solve, 0.99), "<= 100", ""},
      {"ik_median_us", quantile(times.ik, 0.5), "<= 60", "400 +- 100"},
      {"ik_p99_us", quantile(times.ik, 0.99), "<= 60", ""},
      {"observer_median_us", quantile(times.observer, 0.5), "", ""},
      {"physics_step_median_us", quantile(physics, 0.5), "", ""},
      {"physics_step_mujoco_median_us", quantile(mujoco_physics, 0.5), "", ""},
      {"stand_step_ideal_median_us", plants.ideal_median_us, "", ""},
      {"stand_step_realistic_median_us", plants.realistic_median_us, "", ""},
      {"stand_step_mujoco_median_us", plants.mujoco_ideal_median_us, "", ""},
  };

  if (json) {
    JsonObject out;
    for (const Row& row : rows) out.add(row.key, row.value_us);
    out.add("runs_per_core_hour_bullet", runs_bullet).add("runs_per_core_hour_mujoco", runs_mujoco);
    out.add("cycles", cycles).add("repetitions", kRepetitions);
    std::cout << out.str() << std::endl;
    return 0;
  }
  std::printf("bench: %s, %d control cycles (%.2f s of a %.2f s plan), %d replays after 1 warm-up\n",
              scene_path.c_str(), cycles, cycles * setup.control_period_s, rec.plan.duration_s(), kRepetitions);
  std::printf("ctrl_cycle: observer + DCM feedback + wrench QP + admittance + IK (cycles without an MPC solve)\n");
  std::printf("%-30s %12s %10s %14s\n", "figure", "measured_us", "goal_us", "paper_us");
  for (const Row& row : rows) std::printf("%-30s %12.2f %10s %14s\n", row.key, row.value_us, row.goal, row.paper);
  std::printf("(paper: mean +- std on a consumer laptop, LSSOL and QLD solvers; timings are not pass/fail)\n");
  std::printf("runs_per_core_hour: bullet %.0f (%.0f Hz physics), mujoco %.0f (%.0f Hz) (this staircase, %s plant, each "
              "engine's default rate: CPU time of set-up + closed loop, scaled to a %.1f s run)\n",
              runs_bullet, setup.scene.physics_rate_hz, runs_mujoco, mujoco_setup.scene.physics_rate_hz,
              plantName(setup.plant), rec.plan.duration_s() + kRunTailS);
  std::fflush(stdout);
  return 0;
}

Command registerBenchCommand(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Time the controller on HRP-4 with inputs recorded on the paper's staircase (medians, p99 in us)");
  struct Options {
    bool json = false;
    double seconds = 0.0;
  };
  auto o = std::make_shared<Options>();
  bench->add_flag("--json", o->json, "print JSON");
  bench->add_option("--seconds", o->seconds, "record only this much of the climb (0: all of it)")->capture_default_str();
  return {bench, [o] {
            requireInRange("--seconds", o->seconds, nonNegative(kMaxBenchSeconds), "s", " (0: the whole climb)");
            return runBenchCommand(o->json, o->seconds);
          }};
}

}  // namespace stairlab
