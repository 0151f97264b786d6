// What `stairlab tune` optimises: the variables (dotted experiment keys, bounds, log scale), the
// objective (a run metric aggregated over a set of scenes, a fall's penalty), the NLopt algorithm,
// the budget and the seed; parsed once from the experiment's `tune:` section, or the defaults.
//
// Section format (every key optional; absent: the defaults in parentheses; the fixed keys are
// TuneSection's field list below, shown by `stairlab keys tune.`):
//   tune:
//     variables:                       # (kp, ki, kz within kDefaultVariables, log scale)
//       stabilizer.dcm.kp: {low: 1, high: 30, log: true}
//       stabilizer.admittance.cop_x: {low: 0.001, high: 0.05}
//     objective:
//       metric: dcm_error_rms_m        # a numeric run metric (dcm_error_rms_m); no timing metric
//       aggregate: mean                # mean | max over the scenes (mean)
//       scenes:                        # experiment keys -> values, a grid (the file's own scene)
//         scene.step_height_m: [0.10, 0.14, 0.18, 0.22]   # or "range(...)", "linspace(...)"
//       push_limit: {directions: [forward, left], noise_seeds: [0], max_impulse_ns: 64, tolerance_ns: 1}
//     fall_penalty: 1.0                # added to a fallen run's metric, in the metric's unit (1)
//     algorithm: LN_BOBYQA             # see kTuneAlgorithms (LN_BOBYQA)
//     budget: 40                       # objective evaluations at most (40)
//     seed: 0                          # NLopt's seed, for the stochastic algorithms (0)
// metric: push_impulse_survived_ns (kPushLimitMetric) is no run metric: each evaluation bisects the
// largest push impulse survived per direction and noise seed of objective.push_limit (PushLimit.h)
// and the objective is minus the smallest of them (NLopt minimises), so the tuning maximises the
// worst-case push limit; aggregate, scenes and fall_penalty do not apply to it (no scenes allowed).
// A run that fell counts as fall_penalty plus its metric (the penalty alone when the metric is not
// finite). The optimiser works on each variable scaled to [0, 1] (logarithmically with log: true)
// and starts from the experiment's own values clipped into the bounds; each value it proposes is
// rounded to 6 significant digits before it is run, so the database holds readable configs.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/tune/PushLimit.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

// The algorithms accepted (NLopt names): local LN_BOBYQA (>= 2 variables), LN_SBPLX, LN_COBYLA,
// LN_NELDERMEAD; global GN_DIRECT_L (deterministic), GN_CRS2_LM (seeded), G_MLSL_LDS (seeded
// multi-start of LN_BOBYQA from a low-discrepancy sequence).
constexpr const char* kTuneAlgorithms = "LN_BOBYQA|LN_SBPLX|LN_COBYLA|LN_NELDERMEAD|GN_DIRECT_L|GN_CRS2_LM|G_MLSL_LDS";
bool isTuneAlgorithm(const std::string& name);

// The `tune:` section's keys as written. Its field list is the section's only description:
// parseTuneSpec reads the section through it (unknown keys, types and domains as for every
// experiment key) and `stairlab keys` prints it. `variables` and `objective.scenes` stay open maps
// (dotted experiment key -> bounds, or -> values), checked entry by entry by parseTuneSpec. These
// keys are no parameters of a run: they are not in resolved configs or hashes.
inline constexpr const char* kPushLimitMetric = "push_impulse_survived_ns";

struct TuneObjectiveSection {
  std::string metric = "dcm_error_rms_m";
  std::string aggregate = "mean";
  YamlMap scenes;
  PushLimitSpec push_limit;
};

template <class V>
void visitFields(TuneObjectiveSection& c, V&& v) {
  v("metric", c.metric,
    FieldInfo{"", anyValue(),
              "the run metric minimised: a numeric metric of `stairlab outputs` that is no timing, or "
              "push_impulse_survived_ns (maximise the smallest push limit of push_limit)"});
  v("aggregate", c.aggregate, FieldInfo{"", oneOf("mean|max"), "how the metric of the scenes combines"});
  v("scenes", c.scenes,
    FieldInfo{"", anyValue(),
              "scenes of each evaluation: experiment key -> [values] or \"range(...)\", a grid (absent: the file's scene)"});
  v("push_limit", c.push_limit);
}

struct TuneSection {
  YamlMap variables;
  TuneObjectiveSection objective;
  double fall_penalty = 1.0;
  std::string algorithm = "LN_BOBYQA";
  int budget = 40;
  unsigned seed = 0;
};

template <class V>
void visitFields(TuneSection& c, V&& v) {
  v("variables", c.variables,
    FieldInfo{"", anyValue(),
              "tuned keys: numeric experiment key -> {low, high, log} (absent: stabilizer.dcm.kp in [1, 30], ki in [1, 60], "
              "kz in [0.1, 20], log scale)"});
  v("objective", c.objective);
  v("fall_penalty", c.fall_penalty,
    FieldInfo{"", nonNegative(1e6), "added to a fallen run's metric, in the metric's unit"});
  v("algorithm", c.algorithm, FieldInfo{"", oneOf(kTuneAlgorithms), "the NLopt algorithm (LN_BOBYQA needs 2 variables or more)"});
  v("budget", c.budget, FieldInfo{"1", interval(1, 100000), "objective evaluations at most"});
  v("seed", c.seed, FieldInfo{"1", anyValue(), "NLopt's seed, for the stochastic algorithms"});
}

struct TuneVariable {
  std::string key;  // dotted experiment key of a numeric leaf ("stabilizer.dcm.kp")
  double low = 0.0, high = 0.0;
  bool log = false;
};

struct TuneObjective {
  std::string metric = "dcm_error_rms_m";
  std::string aggregate = "mean";  // mean | max
  // Scene axes in file order: key -> values as override texts (one axis word "k=v1,v2" each).
  std::vector<std::pair<std::string, std::string>> scenes;
  PushLimitSpec push_limit;  // metric kPushLimitMetric only

  bool pushLimit() const { return metric == kPushLimitMetric; }
};

struct TuneSpec {
  std::vector<TuneVariable> variables;
  TuneObjective objective;
  double fall_penalty = 1.0;
  std::string algorithm = "LN_BOBYQA";
  int budget = 40;
  unsigned seed = 0;
};

// The variables tuned without a `variables:` key: kp in [1, 30], ki in [1, 60], kz in [0.1, 20], 1/s,
// each on a log scale (the paper's 5, 20, 2 inside).
std::vector<TuneVariable> defaultTuneVariables();

// What `stairlab tune` may give on its command line in place of the section's values.
struct TuneCommandLine {
  std::string algorithm;      // --algorithm; empty: tune.algorithm
  std::optional<int> budget;  // --budget; absent: tune.budget
  std::string metric;         // --objective; empty: tune.objective.metric
};

// The spec of `base` (loaded with the command line's overrides) from its `tune:` section, or the
// defaults when it has none, with `command_line`'s algorithm and budget in place of the file's
// before anything is checked. Errors: one line "SOURCE: key 'tune.…': expected …"
// (YamlConfigError), SOURCE the experiment file, or "command line: option '--budget': expected …"
// for a value the command line gave. Checks keys against the config's numeric leaves and bounds
// against their domains.
TuneSpec parseTuneSpec(const ExperimentConfig& base, const std::string& source, const TuneCommandLine& command_line = {});

// Checks the spec's algorithm, budget, objective and variables; an error names `source`'s key, or
// the command-line option when `command_line` gave the value. Throws YamlConfigError.
void checkTuneSpec(const TuneSpec& spec, const std::string& source, const TuneCommandLine& command_line = {});

// A canonical one-line text of everything but the budget (the tuning's identity with the config).
std::string tuneSpecText(const TuneSpec& spec);
// "mean dcm_error_rms_m over scene.step_height_m=0.1,0.14 (fall_penalty 1)"
std::string describeObjective(const TuneObjective& objective, double fall_penalty);
// [{"key": ..., "low": ..., "high": ..., "log": true}, ...]
std::string variablesJson(const std::vector<TuneVariable>& variables);

}  // namespace stairlab
