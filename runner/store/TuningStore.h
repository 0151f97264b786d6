// The tunings of a results database: one row per tuning (experiment, spec hash, algorithm,
// objective, variables, status, best evaluation) and one per objective evaluation (its point as
// dotted key -> value, objective, falls, runs). The runs of each evaluation are ordinary rows of
// `runs` (same config hashes as a sweep's), so these two tables only index them. Their schema is
// the `tunings` and `tune_evaluations` of ResultsDatabase.h, created on the first tuning (its
// user_version unchanged: a database without them is still a valid version-2 file). A resumed
// tuning (same spec hash) keeps its id and rewrites its evaluations as they are evaluated again
// (read from the runs).
#pragma once

#include <cstdint>
#include <string>

#include "runner/store/ResultsDatabase.h"

namespace stairlab {

struct TuningRow {
  std::string experiment;
  std::string spec_hash;
  std::string algorithm;
  std::string objective;
  std::string variables_json;
};

class TuningStore {
 public:
  // Creates the two tables if absent.
  explicit TuningStore(ResultsDatabase& db);

  // The tuning's id (inserted, or the row of the same spec_hash), its status set to running.
  int64_t ensureTuning(const TuningRow& row);
  void recordEvaluation(int64_t tuning, int idx, const std::string& params_json, double objective, int falls, int runs);
  // Status and best evaluation (-1: NULL); a done tuning drops rows from idx `evaluations` on (an
  // earlier, longer budget's).
  void finish(int64_t tuning, const std::string& status, int best_evaluation, int evaluations);

 private:
  ResultsDatabase& db_;
};

}  // namespace stairlab
