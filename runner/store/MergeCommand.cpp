#include "runner/store/MergeCommand.h"

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <stdexcept>

#include "runner/common/ExitCode.h"
#include "runner/common/StorageError.h"
#include "runner/store/NewDatabaseFile.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/store/ShardMerge.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

// What the merge found, summed over the shards.
struct MergeTotals {
  int running_runs = 0, running_tunings = 0, conflicts = 0;
};

void report(const std::string& shard, const std::string& out_path, const ShardMergeResult& r, MergeTotals& totals) {
  std::fprintf(stderr, "merge: %s: %d runs added, %d updated, %d unchanged, %d running (not merged yet), %zu conflicting\n",
               shard.c_str(), r.added, r.updated, r.unchanged, r.running, r.conflicts.size());
  for (const MetricConflict& c : r.conflicts)
    std::fprintf(stderr, "merge: %s: %s config %s: metrics differ from %s's (kept): %s\n", shard.c_str(), c.experiment.c_str(),
                 c.config_hash.substr(0, 12).c_str(), out_path.c_str(), c.differences.c_str());
  if (r.has_tunings) {
    std::fprintf(stderr, "merge: %s: tunings: %d added, %d updated, %d unchanged, %d running (not merged yet), %zu conflicting\n",
                 shard.c_str(), r.tunings_added, r.tunings_updated, r.tunings_unchanged, r.tunings_running,
                 r.tuning_conflicts.size());
    for (const TuningConflict& c : r.tuning_conflicts)
      std::fprintf(stderr, "merge: %s: tuning of %s, spec %s: evaluations differ from %s's (kept): %s\n", shard.c_str(),
                   c.experiment.c_str(), c.spec_hash.substr(0, 12).c_str(), out_path.c_str(), c.differences.c_str());
  }
  totals.running_runs += r.running;
  totals.running_tunings += r.tunings_running;
  totals.conflicts += static_cast<int>(r.conflicts.size() + r.tuning_conflicts.size());
}

int merge(const MergeOptions& options) {
  if (options.out_path.empty()) throw std::invalid_argument("command line: merge: expected OUT.db then SHARD.db ...");
  if (options.shards.empty()) throw std::invalid_argument("command line: merge: expected at least one SHARD.db after " + options.out_path);
  // Everything is checked, read-only, before anything is opened for writing.
  std::vector<std::string> present;
  int missing = 0;
  std::error_code ec;
  for (const std::string& shard : options.shards) {
    if (!fs::exists(shard, ec)) {
      std::fprintf(stderr, "merge: %s: no such shard database (its task has not run yet): skipped\n", shard.c_str());
      ++missing;
      continue;
    }
    if (fs::equivalent(options.out_path, shard, ec))
      throw ResultsDatabaseError(shard + ": is the output database itself, expected a shard");
    checkShard(shard);
    present.push_back(shard);
  }
  ResultsDatabase::checkBeforeWriting(options.out_path);

  // An existing output is merged into in place, one transaction per shard (a failure keeps the
  // shards merged before it; merging again adds the rest). A new one is built beside it and
  // renamed into place once complete.
  const bool exists = fs::exists(options.out_path, ec) && fs::file_size(options.out_path, ec) > 0;
  std::optional<NewDatabaseFile> fresh;
  if (!exists) fresh.emplace(options.out_path);
  MergeTotals totals;
  int total = 0, done = 0;
  std::string done_text, failed_text, interrupted_text;
  {
    ResultsDatabase out = ResultsDatabase::open(fresh ? fresh->path() : options.out_path);
    for (const std::string& shard : present) report(shard, options.out_path, mergeShard(out, shard), totals);
    const QueryResult counts = out.query(
        "SELECT COUNT(*), COALESCE(SUM(status = 'done'), 0), COALESCE(SUM(status = 'error'), 0),"
        " COALESCE(SUM(status = 'interrupted'), 0) FROM runs");
    const auto& c = counts.rows.at(0);
    total = std::stoi(c[0].text);
    done = std::stoi(c[1].text);
    done_text = c[1].text, failed_text = c[2].text, interrupted_text = c[3].text;
  }
  if (fresh) fresh->commit();
  std::fprintf(stderr, "merge: %s: %d runs: %s done, %s failed, %s interrupted\n", options.out_path.c_str(), total,
               done_text.c_str(), failed_text.c_str(), interrupted_text.c_str());
  const int running = totals.running_runs + totals.running_tunings;
  if (missing > 0 || running > 0)
    std::fprintf(stderr, "merge: %d shards missing, %d runs%s still running: merge again when they are done\n", missing,
                 totals.running_runs,
                 totals.running_tunings > 0 ? (" and " + std::to_string(totals.running_tunings) + " tunings").c_str() : "");
  if (totals.conflicts > 0)
    std::fprintf(stderr, "merge: %d runs or tunings differ between shards for the same config or spec hash\n", totals.conflicts);
  return missing == 0 && running == 0 && totals.conflicts == 0 && done == total ? kExitDone : kExitSomeRunsFailed;
}

}  // namespace

int runMergeCommand(const MergeOptions& options) {
  try {
    return merge(options);
  } catch (const ResultsDatabaseError& e) {
    std::fprintf(stderr, "stairlab: merge: %s%s\n", e.storageFailed() ? "storage failed: " : "", e.what());
    return e.storageFailed() ? kExitStorageFailed : kExitBadInput;
  } catch (const StorageError& e) {
    std::fprintf(stderr, "stairlab: merge: storage failed: %s\n", e.what());
    return kExitStorageFailed;
  } catch (const std::bad_alloc&) {
    return exitOutOfMemory();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stairlab: merge: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace stairlab
