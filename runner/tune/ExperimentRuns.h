// What every run of a tuning's evaluation and of a push-limit bisection shares: the experiment
// file loaded once without overrides (its sweep section cleared: the runs' keys are words), the
// command line's fixed key=value words, how the runs are started, and the scene-derivation lines
// printed so far (shared by copies: each line once per command, not once per plan).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/sweep/DerivationLines.h"
#include "runner/sweep/SweepCommand.h"

namespace stairlab {

struct ExperimentRuns {
  ExperimentConfig base;                     // the file loaded without overrides, its sweep section cleared
  std::string experiment_path;
  std::vector<std::string> fixed_overrides;  // key=value words every run gets
  SweepOptions sweep;                        // jobs, executable, run timeout, db path
  std::shared_ptr<DerivationLines> derivation_lines = std::make_shared<DerivationLines>();
};

// Loads `experiment_path` (throws the loader's one-line error) into the runs' base.
ExperimentRuns experimentRuns(const std::string& experiment_path, const std::vector<std::string>& overrides, int jobs,
                              const std::string& executable, double run_timeout_s, const std::string& db_path);

// The runs' database opened for writing: checked first (a stairlab database, intact, or none yet;
// its folder created), the binary's provenance set, the experiment file recorded under `name`.
// Returns the database and sets `experiment` to its id.
ResultsDatabase openRunsDatabase(const ExperimentRuns& runs, const std::string& name, const std::string& executable,
                                 int64_t& experiment);

}  // namespace stairlab
