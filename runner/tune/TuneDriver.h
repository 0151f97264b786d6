// The NLopt side of `stairlab tune`: the variables scaled to [0, 1] (log scale where asked), the
// algorithm, the budget and the seed, and an objective given as a function, so the same plumbing
// serves the simulation's objective and a cheap synthetic one in tests. Deterministic: NLopt's
// RNG is seeded, proposed values are rounded to 6 significant digits, and the same objective
// gives the same sequence of evaluations.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "runner/tune/TuneSpec.h"

namespace stairlab {

struct TuneEvaluation {
  std::vector<double> values;  // one per spec variable, as run (rounded)
  double objective = 0.0;
  int falls = 0;
  int runs = 0;
};

// Evaluates `values` (one per variable) into out.objective, falls, runs; false stops the tuning
// (interrupted, or runs failed). May throw: the tuning stops and the exception propagates.
using TuneObjectiveFunction = std::function<bool(const std::vector<double>& values, TuneEvaluation& out)>;
// Called after each evaluation with its index (0-based) before the next is asked for.
using TuneEvaluationSink = std::function<void(int index, const TuneEvaluation& evaluation)>;

struct TuneResult {
  std::vector<TuneEvaluation> evaluations;
  int best = -1;          // index of the lowest objective (the first of equals); -1 when none
  bool stopped = false;   // the objective function asked to stop
  std::string stop_text;  // why NLopt ended ("budget", "converged (xtol)", ...)
};

// `start`: one value per variable (the experiment's), clipped into the bounds.
TuneResult runTuneDriver(const TuneSpec& spec, const std::vector<double>& start, const TuneObjectiveFunction& objective,
                         const TuneEvaluationSink& sink = {});

// A value as the tuner runs it: 6 significant digits, clipped into [v.low, v.high].
double tuneValue(const TuneVariable& v, double value);

}  // namespace stairlab
