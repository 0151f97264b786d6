// The tunings of a results database: one row per tuning (experiment, spec hash, algorithm,
// objective, variables, status, best evaluation) and one per objective evaluation (its point as
// dotted key -> value, objective, falls, runs). The runs of each evaluation are ordinary rows of
// `runs` (same config hashes as a sweep's), so these two tables only index them.
//
//   tunings           id INTEGER PRIMARY KEY, experiment TEXT (name), spec_hash TEXT UNIQUE
//                     (SHA-256 of the spec without its budget, the resolved base config and the
//                     model files), algorithm TEXT, objective TEXT ("mean dcm_error_rms_m over ..."),
//                     variables_json TEXT ([{"key", "low", "high", "log"}, ...]), status TEXT
//                     ('running', 'done', 'interrupted', 'failed'), best_evaluation INTEGER (idx)
//   tune_evaluations  tuning_id INTEGER, idx INTEGER (from 0, in NLopt's order), params_json TEXT
//                     ({"stabilizer.dcm.kp": 5, ...}), objective REAL, falls INTEGER, runs INTEGER;
//                     PRIMARY KEY(tuning_id, idx)
// Created with IF NOT EXISTS beside the schema of ResultsDatabase.h (its user_version unchanged:
// a database without them is still a valid version-2 file). A resumed tuning (same spec hash)
// keeps its id and rewrites its evaluations as they are evaluated again (read from the runs).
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
