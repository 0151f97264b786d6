// The push limits of a results database (`stairlab push-limit`, and the push objective of
// `stairlab tune`): one row per (point, direction, noise seed) with the largest impulse survived
// and the smallest fallen found by bisection, and the run ids of both. The probes themselves are
// ordinary rows of `runs`, so this table only indexes them. Created on first use (the schema
// version stays 2):
//   push_limits  id INTEGER PRIMARY KEY, experiment TEXT, point_hash TEXT (the point's resolved
//                config, the model files and the bisection's settings), overrides TEXT (the
//                point's key=value words, space-separated; '' for the file's own values),
//                params_json TEXT (every parameter of the point, flat JSON), direction TEXT,
//                noise_seed INTEGER, push_tread INTEGER, push_phase REAL, push_duration_s REAL,
//                max_impulse_ns REAL, tolerance_ns REAL, survived_ns REAL (largest survived; 0
//                when the unpushed run fell), fell_ns REAL (smallest fallen; NULL when max
//                survived), probes INTEGER, survived_run_id INTEGER, fell_run_id INTEGER,
//                UNIQUE(point_hash, direction, noise_seed)
#pragma once

#include <cstdint>
#include <string>

#include "runner/store/ResultsDatabase.h"

namespace stairlab {

struct PushLimitRow {
  std::string experiment, point_hash, overrides, params_json, direction;
  unsigned noise_seed = 0;
  int push_tread = 0;
  double push_phase = 0.0, push_duration_s = 0.0, max_impulse_ns = 0.0, tolerance_ns = 0.0;
  double survived_ns = 0.0, fell_ns = 0.0;  // fell_ns not finite: stored NULL
  int probes = 0;
  int64_t survived_run_id = 0, fell_run_id = 0;  // 0: stored NULL
};

class PushLimitStore {
 public:
  explicit PushLimitStore(ResultsDatabase& db);  // creates the table if absent
  void record(const PushLimitRow& row);           // inserts, or replaces the row of the same key

 private:
  ResultsDatabase& db_;
};

}  // namespace stairlab
