// The largest push impulse survived, per direction and noise seed, for one point of an experiment
// (issue 22 §3): the unpushed run of each seed, then one ImpulseBisection per (direction, seed) on
// simulation.plant.push_impulse_ns, all advanced together one probe per round so each round is one
// parallel batch of runs. Every probe is an ordinary run of the results database (a sweep's config
// hashes: a probe run before is read back, not run again); the limits go to its push_limits table
// (runner/store/PushLimitStore.h). Where the push falls (tread, phase, duration, link) is the
// experiment's simulation.plant.push_* keys; the seed key is simulation.noise_seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "runner/store/PushLimitStore.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/tune/ExperimentRuns.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

// The bisections' settings: `stairlab push-limit`'s options and `tune.objective.push_limit`.
struct PushLimitSpec {
  std::vector<std::string> directions{"forward", "backward", "left", "right"};
  std::vector<std::string> noise_seeds{"0"};  // simulation.noise_seed values
  double max_impulse_ns = 64.0;
  double tolerance_ns = 1.0;
};

template <class V>
void visitFields(PushLimitSpec& c, V&& v) {
  v("directions", c.directions, FieldInfo{"", anyValue(), "push directions bisected: forward, backward, left, right"});
  v("noise_seeds", c.noise_seeds, FieldInfo{"", anyValue(), "simulation.noise_seed of each bisection, e.g. [0, 1, 2]"});
  v("max_impulse_ns", c.max_impulse_ns, FieldInfo{"N·s", aboveUpTo(0.0, 1000.0), "top of the bisected impulse range [0, max]"});
  v("tolerance_ns", c.tolerance_ns,
    FieldInfo{"N·s", aboveUpTo(0.0, 1000.0), "the bisection stops when survived and fallen impulses are this close"});
}

// Throws YamlConfigError "SOURCE: key 'PREFIX.…': expected …" for an unknown direction, a seed
// that is no non-negative integer, none of either, or tolerance above max.
void checkPushLimitSpec(const PushLimitSpec& spec, const std::string& source, const std::string& prefix);
std::vector<unsigned> noiseSeeds(const PushLimitSpec& spec);  // checked spec only
// "forward, backward, left, right x noise seeds 0, 1, 2, impulse in [0, 64] N·s to 1 N·s"
std::string describePushLimitSpec(const PushLimitSpec& spec);

// The runs' shared setting (fixed_overrides: the point's key=value words) and the checked spec.
struct PushLimitSetup : ExperimentRuns {
  PushLimitSpec spec;
};

// One bisection's limit: its push_limits row (direction, noise_seed, survived_ns: largest impulse
// survived, 0 when the unpushed run fell; fell_ns: smallest fallen, inf when max survived, 0 when
// the unpushed run fell; probes: pushed runs; run ids, 0 for none) and whether the unpushed run fell.
struct PushLimitResult : PushLimitRow {
  bool unpushed_fell = false;
};

// The runs of every probe, validated before any runs (throws on bad input). Runs the bisections
// into `db` under `experiment`, records each limit in push_limits and fills `out` (directions
// slowest, then seeds). Returns the sweep's exit code: 0, or 1 (runs failed), 3, 130.
// `counts`: the runs the bisections needed (run now or read back) and how many of them fell.
struct PushLimitCounts {
  int runs = 0;
  int falls = 0;
};
int findPushLimits(const PushLimitSetup& setup, ResultsDatabase& db, int64_t experiment, std::vector<PushLimitResult>& out,
                   PushLimitCounts& counts);

// Loads the experiment with `overrides` and the largest probe of every direction (and each seed),
// as the bisection would: throws the loader's one-line error (a push on a tread no single support
// stands on, a run ending before the push, ...) before anything is written.
void checkPushLimitProbes(const std::string& experiment_path, const std::vector<std::string>& overrides,
                          const PushLimitSpec& spec);

// The smallest limit of `results` (what the tuning maximises).
double smallestLimit(const std::vector<PushLimitResult>& results);

}  // namespace stairlab
