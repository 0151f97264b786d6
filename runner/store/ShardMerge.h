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
//     metrics (wallTimeMetrics()) differ between any two executions and are not compared.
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

struct ShardMergeResult {
  int experiments_added = 0;
  int added = 0;      // runs new to the output
  int updated = 0;    // runs that replaced a lower-ranked one
  int unchanged = 0;  // same status (and, when done, the same metrics) already there
  int running = 0;    // running or queued in the shard: not merged yet
  std::vector<MetricConflict> conflicts;
};

// The metrics of a run that measure wall time (ctrl_cycle_median_ms, realtime_factor, ...): the
// ClosedLoopMetrics fields whose doc says "wall time".
std::vector<std::string> wallTimeMetrics();

// Merges the stairlab database at `shard_path` into `out` in one transaction (nothing written
// when it throws). Throws ResultsDatabaseError when the shard is not a readable stairlab database
// of this schema version, or is `out`'s own file.
ShardMergeResult mergeShard(ResultsDatabase& out, const std::string& shard_path);

}  // namespace stairlab
