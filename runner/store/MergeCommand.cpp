#include "runner/store/MergeCommand.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "runner/common/ExitCode.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/store/ShardMerge.h"

namespace stairlab {
namespace {

int merge(const MergeOptions& options) {
  if (options.out_path.empty()) throw std::invalid_argument("command line: merge: expected OUT.db then SHARD.db ...");
  if (options.shards.empty()) throw std::invalid_argument("command line: merge: expected at least one SHARD.db after " + options.out_path);
  std::vector<std::string> present;
  int missing = 0;
  for (const std::string& shard : options.shards) {
    if (!std::filesystem::exists(shard)) {
      std::fprintf(stderr, "merge: %s: no such shard database (its task has not run yet): skipped\n", shard.c_str());
      ++missing;
      continue;
    }
    ResultsDatabase::openReadOnly(shard);
    present.push_back(shard);
  }
  const std::filesystem::path parent = std::filesystem::path(options.out_path).parent_path();
  if (!parent.empty() && !std::filesystem::exists(parent)) std::filesystem::create_directories(parent);
  ResultsDatabase out = ResultsDatabase::open(options.out_path);
  int running = 0, conflicts = 0;
  for (const std::string& shard : present) {
    const ShardMergeResult r = mergeShard(out, shard);
    std::fprintf(stderr, "merge: %s: %d runs added, %d updated, %d unchanged, %d running (not merged yet), %zu conflicting\n",
                 shard.c_str(), r.added, r.updated, r.unchanged, r.running, r.conflicts.size());
    for (const MetricConflict& c : r.conflicts)
      std::fprintf(stderr, "merge: %s: %s config %s: metrics differ from %s's (kept): %s\n", shard.c_str(),
                   c.experiment.c_str(), c.config_hash.substr(0, 12).c_str(), options.out_path.c_str(),
                   c.differences.c_str());
    running += r.running;
    conflicts += static_cast<int>(r.conflicts.size());
  }
  const QueryResult counts = out.query(
      "SELECT COUNT(*), COALESCE(SUM(status = 'done'), 0), COALESCE(SUM(status = 'error'), 0),"
      " COALESCE(SUM(status = 'interrupted'), 0) FROM runs");
  const auto& c = counts.rows.at(0);
  const int total = std::stoi(c[0].text), done = std::stoi(c[1].text);
  std::fprintf(stderr, "merge: %s: %d runs: %s done, %s failed, %s interrupted\n", options.out_path.c_str(), total,
               c[1].text.c_str(), c[2].text.c_str(), c[3].text.c_str());
  if (missing > 0 || running > 0)
    std::fprintf(stderr, "merge: %d shards missing, %d runs still running: merge again when they are done\n", missing, running);
  if (conflicts > 0)
    std::fprintf(stderr, "merge: %d runs have metrics that differ between shards for the same config hash\n", conflicts);
  return missing == 0 && running == 0 && conflicts == 0 && done == total ? kExitDone : kExitSomeRunsFailed;
}

}  // namespace

int runMergeCommand(const MergeOptions& options) {
  try {
    return merge(options);
  } catch (const ResultsDatabaseError& e) {
    std::fprintf(stderr, "stairlab: merge: %s%s\n", e.storageFailed() ? "storage failed: " : "", e.what());
    return e.storageFailed() ? kExitStorageFailed : kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stairlab: merge: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace stairlab
