// The objective of `stairlab tune` on the simulation: one point (a value per tune variable) run on
// every scene of the objective as the runs of a small sweep (RunPlan + runPlannedSweep), so they
// are ordinary runs of the results database with a sweep's config hashes: a point evaluated
// before, by a tuning or a sweep of the same file, is read back, not run again.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "runner/store/ResultsDatabase.h"
#include "runner/sweep/RunPlan.h"
#include "runner/tune/ExperimentRuns.h"
#include "runner/tune/TuneDriver.h"
#include "runner/tune/TuneSpec.h"

namespace stairlab {

// One scene's run of an evaluated point.
struct SceneRun {
  std::string scene;   // "scene.step_height_m=0.185" (the objective's scene keys, as run)
  int64_t run_id = 0;
  int fell = 0;
  double metric = 0.0;  // the objective's metric (NaN when absent)
  double value = 0.0;   // what it adds to the objective: the metric, plus fall_penalty after a fall
};

struct SceneEvaluation {
  TuneEvaluation evaluation;
  std::vector<SceneRun> runs;  // in the plan's order (scene axes as a grid, first slowest)
};

// The runs' shared setting (fixed_overrides: the command line's key=value words) and the spec.
struct SceneObjectiveSetup : ExperimentRuns {
  TuneSpec spec;
};

// The runs of `values` on every scene, planned and validated; writes nothing. Throws on bad input.
RunPlan planEvaluation(const SceneObjectiveSetup& setup, const std::vector<double>& values);

// Runs (or reads) the point's runs in `db` under `experiment` and aggregates them. Returns the
// sweep's exit code: 0 with `out` filled, else 1 (runs failed), 3 (storage) or 130 (interrupted).
int evaluateOnScenes(const SceneObjectiveSetup& setup, const std::vector<double>& values, ResultsDatabase& db,
                     int64_t experiment, SceneEvaluation& out);

// The push objective (spec.objective.pushLimit()): the point's push limits per direction and noise
// seed (PushLimit.h), one SceneRun each ("forward noise_seed=0": metric the largest impulse
// survived, run_id its run, fell 1 when the unpushed run fell), objective minus the smallest.
// Returns the exit code as evaluateOnScenes does.
int evaluatePushLimits(const SceneObjectiveSetup& setup, const std::vector<double>& values, ResultsDatabase& db,
                       int64_t experiment, SceneEvaluation& out);

// The aggregate of the runs' values: mean or max.
double aggregateValues(const std::string& aggregate, const std::vector<double>& values);
// A run's contribution: the metric, plus fall_penalty after a fall (the penalty alone for a
// non-finite metric).
double runValue(double metric, bool fell, double fall_penalty);

}  // namespace stairlab
