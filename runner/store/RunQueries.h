// The questions commands ask of the runs table, answered here so that every SQL string of
// stairlab lives in runner/store/ (tests/rooms/check_includes.py refuses SQL elsewhere).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "runner/store/ResultsDatabase.h"

namespace stairlab {

// Done runs of `experiment` made by another build than `p`: one row per (commit, binary).
struct OtherBuildRuns {
  std::string git_commit;     // "unknown" when not recorded
  std::string binary_sha256;  // "" when not recorded
  int64_t count = 0;
};
std::vector<OtherBuildRuns> doneRunsOfOtherBuilds(ResultsDatabase& db, int64_t experiment, const Provenance& p);

// Ids of the `running` runs of `experiment` claimed by a host other than `host`.
std::vector<int64_t> runningRunsOfOtherHosts(ResultsDatabase& db, int64_t experiment, const std::string& host);
// (host, count) of those runs, by host name.
std::vector<std::pair<std::string, int64_t>> otherHostsHoldingRuns(ResultsDatabase& db, int64_t experiment,
                                                                 const std::string& host);

// config_hash -> status of every run.
std::map<std::string, std::string> runStatusByHash(ResultsDatabase& db);

// The experiment names the database holds, sorted.
std::vector<std::string> experimentNames(ResultsDatabase& db);

// One stored run as `stairlab rerun` reads it; throws std::invalid_argument naming the database
// when there is no such run.
struct StoredRunRow {
  std::string experiment, status, config_json, git_commit, binary_sha256, assets_json;
};
StoredRunRow storedRunRow(ResultsDatabase& db, int64_t run_id);

// A run's stored metrics: name -> (value_real or NaN, value_text).
std::map<std::string, std::pair<double, std::string>> storedRunMetrics(ResultsDatabase& db, int64_t run_id);

// The done run of `experiment` with `config_hash`: its id, its `fell` and its `metric` (NaN when
// absent); false when there is none.
struct DoneRunMetric {
  int64_t run_id = 0;
  double fell = 0.0;
  double metric = 0.0;
};
bool doneRunMetric(ResultsDatabase& db, int64_t experiment, const std::string& config_hash, const std::string& metric,
                   DoneRunMetric& out);

}  // namespace stairlab
