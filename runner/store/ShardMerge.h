// Merges one shard's results database into another (`stairlab merge`): experiments by (name,
// file hash), runs by (experiment, config hash), each run with its own provenance, parameters and
// metrics as the shard stored them. Idempotent: merging a shard again changes nothing.
//
// Per run of the shard, by status rank done > error > interrupted (running and queued runs are
// still being written: left out and counted, merged by a later merge once done):
//   - no run of that hash in the output: copied;
//   - a lower-ranked run there (error, then done after a --retry-failed; interrupted, then done):
//     replaced by the shard's;
//   - done in both with metrics that differ (name, value, text compared exactly: runs are
//     deterministic): kept as it is and reported as a conflict; equal: unchanged. The wall-time
//     metrics (timingMetrics(), runner/config/ClosedLoopMetrics.h) differ between any two executions and are not compared.
// Tunings (`stairlab tune`) by spec hash, each with its evaluations under the output's own id
// (ids are the output's: a shard's tuning 1 may become 3), by status rank done > failed >
// interrupted (running: still being written or killed, left out and counted until the tuning
// is run again to its end):
//   - no tuning of that spec hash in the output: copied with its evaluations;
//   - a lower-ranked one there, or one of equal rank whose evaluations are the first of the
//     shard's (the same tuning run on with a larger budget): replaced by the shard's;
//   - equal rank, the shard's evaluations the first of the output's (or all of them): unchanged;
//   - otherwise the evaluations disagree: kept as it is and reported as a conflict.
// Every table of the schema (ResultsDatabase::schemaTables()) is merged by one of these rules; a
// shard holding a table outside the schema is refused (its rows would be dropped).
#pragma once

#include <string>
#include <vector>

#include "runner/store/ResultsDatabase.h"

namespace stairlab {

struct MetricConflict {
  std::string experiment;   // its name
  std::string config_hash;
  std::string differences;  // "dcm_error_rms_m 0.012 vs 0.013, fell 0 vs 1" (output's vs shard's)
};

struct TuningConflict {
  std::string experiment;   // its name
  std::string spec_hash;
  std::string differences;  // "6 evaluations vs 4, first differing #2" (output's vs shard's)
};

struct ShardMergeResult {
  int experiments_added = 0;
  int added = 0;      // runs new to the output
  int updated = 0;    // runs that replaced a lower-ranked one
  int unchanged = 0;  // same status (and, when done, the same metrics) already there
  int running = 0;    // running or queued in the shard: not merged yet
  std::vector<MetricConflict> conflicts;
  bool has_tunings = false;  // the shard holds a tunings table
  int tunings_added = 0, tunings_updated = 0, tunings_unchanged = 0;
  int tunings_running = 0;   // running in the shard: not merged yet
  std::vector<TuningConflict> tuning_conflicts;
};

// The tables mergeShard merges, each by one of the rules above. Every table of
// ResultsDatabase::schemaTables() must be one: mergeShard throws std::logic_error otherwise.
std::vector<std::string> mergedTables();

// The shard at `path` opened read-only: a stairlab database of this schema version with no table
// outside the schema and a spec hash on every tuning. Throws ResultsDatabaseError, one line naming
// the shard (and the table), otherwise. checkShard adds SQLite's quick_check (checkIntegrity).
ResultsDatabase openShard(const std::string& path);
void checkShard(const std::string& path);

// Merges the stairlab database at `shard_path` (openShard; attached read-only, never written)
// into `out` in one transaction (nothing written when it throws). Throws ResultsDatabaseError
// when openShard does, or when the shard is `out`'s own file.
ShardMergeResult mergeShard(ResultsDatabase& out, const std::string& shard_path);

}  // namespace stairlab
