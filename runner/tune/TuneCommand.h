// `stairlab tune FILE [key=value ...] --db DB [--budget N] [--algorithm NAME] [--jobs N]`: NLopt
// over the experiment's `tune:` variables (TuneSpec.h), each objective evaluation the runs of one
// point on the objective's scenes in the results database (SceneObjective.h), recorded in its
// tunings tables (TuningStore.h). Seeded and deterministic: the same command gives the same
// sequence of evaluations, so a killed tuning started again replays its finished evaluations from
// the database (read, not run) and goes on. Ends with the best point next to the file's own
// values (the paper's gains in the paper's experiments), both with their metric per scene.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace stairlab {

struct TuneOptions {
  std::string experiment_path;
  std::vector<std::string> overrides;  // key=value words: fixed overrides of every run
  std::string db_path;
  std::optional<int> budget;           // evaluations (>= 1); absent = the spec's (default 40)
  std::string algorithm;               // empty = the spec's (default LN_BOBYQA)
  std::string objective_metric;        // --objective; empty = tune.objective.metric
  int jobs = 0;                        // runs of one evaluation at once; 0 = the number of cores
  std::string executable;              // the stairlab binary of the runs; empty = this process's
  double run_timeout_s = 0.0;          // as sweep --run-timeout
};

// Returns the exit code: 0 done, 1 runs failed (the tuning stops, its status 'failed'), 2 bad
// input (nothing written: the experiment, the spec with the command line's algorithm and budget,
// and an existing database, which must be a stairlab database passing SQLite's quick_check, are
// all checked before anything is written), 3 storage failed, 130 interrupted (status
// 'interrupted'; the same command resumes).
int runTuneCommand(const TuneOptions& options);

}  // namespace stairlab
