// Expands an experiment's `sweep:` section and the command line's key=value words into the list of
// runs of a parameter sweep (Hydra-style). Points are deterministic: the same inputs give the same
// runs, with the same override text, so identical points hash to identical configs.
//
// Section format (every key optional; the fixed keys are SweepSection's field list below, shown by
// `stairlab keys sweep.`):
//   sweep:
//     mode: grid              # grid (default) | zip | random | lhs
//     parameters:             # dotted experiment keys (experimentKeys()), in axis order
//       stabilizer.dcm.kp: [1, 3, 5]                 # a list of values
//       scene.step_height_m: "range(0.10, 0.25, 0.05)"  # start, stop (excluded), step
//       stabilizer.dcm.ki: "linspace(0, 20, 5)"      # n values, both ends included
//       stabilizer.mpc.jerk_weight: "logspace(-3, 0, 4)"  # 10^a .. 10^b, n values, both ends
//       stabilizer.admittance.com_x: {low: 0, high: 30}   # random/lhs only: uniform in [low, high]
//       stabilizer.dcm.kz: {low: 0.1, high: 10, log: true}  # random/lhs only: log-uniform
//       stabilizer.admittance.cop_x+stabilizer.admittance.cop_y: [0.005, 0.01]  # tied keys: one axis
//     samples: 20             # random and lhs only (required there): number of points
//     seed: 0                 # sampling seed of random and lhs (default 0)
//     replicates: 1           # runs per point, with derived seeds (default 1)
// A scalar value is parsed like a command-line value ("1,3,5", "range(...)", or one value).
//
// Values:
//   - range(a, b, step) follows Python: a, a + step, ... while strictly before b (b is excluded);
//     step 0 is an error, and so is a step whose sign gives no value. Values are computed as
//     a + k * step (never accumulated) and rounded to 15 significant digits, so
//     range(0.10, 0.25, 0.05) is exactly 0.1, 0.15, 0.2 and the end test is made on the rounded value.
//   - linspace(a, b, n): n >= 1 values a + i (b - a) / (n - 1), both ends exact; logspace(a, b, n):
//     10^v for the same v. Both rounded to 15 significant digits like range.
//   - Numbers are printed canonically (jsonNumber: shortest round-trip), so "0.10" and "0.1" give the
//     same override text. Other values (names, booleans) are kept as written.
//
// Tied keys: a parameter name (or a command-line word's text before '=') "key1+key2[+...]" makes one
// axis that sets every key to the same value at each point (the paper's A_cop: cop_x and cop_y
// together), in any mode; its overrides list the keys in the order written. The keys must be
// distinct known experiment keys taking the same kind of value (numbers, or text), none a list of
// names; values are read once, as for a single key. Errors name the tie ("sweep parameter 'a+b':
// ..."), a bad value names the word ("sweep value 'a+b=v': ..."). A fixed tie word a+b=v sets
// both keys (two fixed overrides).
//
// Modes (axis order: section parameters in file order, then new command-line axes in order):
//   - grid: cartesian product; the first axis varies slowest, the last fastest.
//   - zip: point i takes value i of every axis; all axes must have the same length.
//   - random: `samples` points; each coordinate drawn uniform (or log-uniform) in [low, high], or a
//     value drawn uniformly from a list axis. Draws come from std::mt19937_64(seed), one 64-bit word
//     per coordinate, sample by sample and axis by axis, mapped to [0, 1) as (word >> 11) * 2^-53
//     (no std:: distributions: their output differs between standard libraries).
//   - lhs: Latin hypercube of `samples` points: for each axis a seeded permutation assigns sample i
//     to stratum perm[i] of N equal strata of [0, 1), then a jitter within the stratum. Draws: the
//     permutations axis by axis (Fisher-Yates, bounded integers by rejection), then the jitters sample
//     by sample, axis by axis. A list axis maps u in [0, 1) to value floor(u * size).
//   Log-uniform mapping uses std::log/std::exp, the one step that relies on the C math library.
//
// Replicates: each point is repeated K times, consecutively. Replicate 0 keeps the point's
// simulation.seed; replicate r > 0 gets a seed hashed from (that seed, r) with splitmix64, the same for
// every point (paired comparisons). With K > 1 every run's overrides end with simulation.seed=S; with
// K = 1 no seed override is added, so a one-point sweep hashes like a plain `stairlab run`.
//
// Command-line words (key=value):
//   - a value with a comma, a range/linspace/logspace call, or a [list] is an axis; it takes its keys
//     out of the axes holding them (an axis left without keys is dropped, a tie keeps its other
//     keys) and stands in place of the first of them, or is appended as a new axis;
//   - any other value is a fixed override applied to every run, and takes its key(s) out of the axes
//     as above (fixing cop_x of a tied cop_x+cop_y leaves an axis of cop_y);
//   - sweep.mode, sweep.samples, sweep.seed and sweep.replicates set the section's options (read
//     through SweepSection's field list like the file's, "command line" naming them in errors).
//   List-of-strings keys (robot.locked_joints) take their value as one fixed override.
//
// Validation: every error is one line "SOURCE: ..." naming the experiment file (section problems)
// or "command line" (words), the key and the expected form. Every distinct list value (and low and
// high of sampled axes) is loaded once through loadExperiment (domains, names, rules: "sweep value
// 'k=v': ..."); each point then sets its axes' leaves on one resolved config (sampled values parsed
// and domain-checked) and runs the cross-field rules, checkRules ("sweep point N (k=v, ...): ...").
// An axis that is no single leaf (scene.file) loads every point instead. With replicates > 1 a
// fixed simulation.seed word is dropped from fixed_overrides: every point's seed override carries it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/YamlConfig.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

// The `sweep:` section's keys. Its field list is the section's only description: expandSweep reads
// the file's section and the command line's sweep.* words through it (unknown keys, types and
// domains as for every experiment key), and `stairlab keys` prints it. `parameters` stays an open
// map (dotted experiment key -> axis), checked entry by entry by expandSweep. These keys are no
// parameters of a run: they are not in resolved configs or hashes.
struct SweepSection {
  std::string mode = "grid";
  YamlMap parameters;
  int samples = 0;  // 0: not given (random and lhs require it, grid and zip refuse it)
  uint64_t seed = 0;
  int replicates = 1;
};

template <class V>
void visitFields(SweepSection& c, V&& v) {
  v("mode", c.mode,
    FieldInfo{"", oneOf("grid|zip|random|lhs"),
              "how axes make points: cartesian product, lists side by side, uniform samples, Latin hypercube"});
  v("parameters", c.parameters,
    FieldInfo{"", anyValue(),
              "axes: dotted experiment key (or tied keys key1+key2, one axis) -> [values], \"range(a, b, step)\", \"linspace(a, b, n)\", "
              "\"logspace(a, b, n)\" or {low, high, log} (random, lhs)"});
  v("samples", c.samples,
    FieldInfo{"1", nonNegative(1000000), "points of mode random or lhs (required there, refused by grid and zip)"});
  v("seed", c.seed, FieldInfo{"1", anyValue(), "sampling seed of modes random and lhs"});
  v("replicates", c.replicates,
    FieldInfo{"1", interval(1, 10000), "runs per point; replicate r > 0 gets a seed derived from simulation.seed"});
}

struct SweepPoint {
  std::vector<std::string> overrides;  // "a.b=value", canonical text, in axis order (+ simulation.seed)
  unsigned seed = 0;                   // the run's simulation.seed
  int replicate = 0;                   // 0 .. replicates - 1
  int index = 0;                       // position in SweepSpec::points (0-based run number)
  int design = 0;                      // parameter combination, shared by the replicates of a point
};

struct SweepSpec {
  std::string mode;                          // grid | zip | random | lhs
  std::vector<std::string> fixed_overrides;  // applied to every run, before the point's overrides
  std::vector<SweepPoint> points;  // empty from streamSweep
  int runs = 0;                     // points expanded, replicates included (points.size() when kept)
  int replicates = 1;
};

// `base` is the experiment loaded without overrides (its `sweep` section, `source` path and seed are
// used); `cli_args` are the command line's key=value words; `source` names the experiment file in
// messages (base.source when empty). Throws YamlConfigError with a one-line message.
// `on_point`, when given, is called once per design point (before its replicates are added) with
// the point and its resolved config, equal to loadExperiment(file, runOverrides(spec, point)) but
// without loading the file again: callers that hash every run need not reload 10^6 experiments.
// Called once per run, replicates included (each with its own simulation.seed).
using SweepPointVisitor = std::function<void(const SweepPoint&, const ExperimentConfig&)>;
SweepSpec expandSweep(const ExperimentConfig& base, const std::vector<std::string>& cli_args,
                      const std::string& source, const SweepPointVisitor& on_point = {});
// The same, keeping no point: each is handed to `on_point` and forgotten (spec.points stays empty,
// spec.runs counts them), so a 10^6-point sweep expands in constant memory. An exception thrown by
// on_point ends the expansion and propagates.
SweepSpec streamSweep(const ExperimentConfig& base, const std::vector<std::string>& cli_args, const std::string& source,
                      const SweepPointVisitor& on_point);

// The overrides of one run: the fixed overrides, then the point's.
std::vector<std::string> runOverrides(const SweepSpec& spec, const SweepPoint& point);

// One line for --dry-run: "#3 stabilizer.dcm.kp=3 scene.step_height_m=0.15 (seed 0)", with the
// replicate when it is not 0 ("(replicate 1, seed 1234)"); "(no overrides)" for an empty point.
std::string describePoint(const SweepPoint& point);

}  // namespace stairlab
