// `stairlab merge OUT.db SHARD.db...`: joins the databases of a sweep's shards (one per Slurm
// array task) into one, idempotently (runner/store/ShardMerge.h), and says what is still missing.
#pragma once

#include <string>
#include <vector>

namespace stairlab {

struct MergeOptions {
  std::string out_path;             // the merged database (created with its parent folders if absent)
  std::vector<std::string> shards;  // shard databases, merged in this order
};

// Every existing shard is checked, read-only, before the output is opened: a file that is not a
// stairlab database of this version, holds a table outside its schema or fails SQLite's
// quick_check is bad input (exit 2, one line naming it; nothing written, no file made). So is an
// existing output that fails the same checks. A shard file that does not exist (its task has not
// run) is reported and skipped. A shard is attached read-only: never written, its journal mode
// untouched. A new output is built beside its path and renamed into place once complete (with the
// parent folders it needs), so a failure leaves no new file; an existing one is merged into in
// place, one transaction per shard. One line per shard on stderr (and one for its tunings when it
// has any), each conflict on its own line, then the output's run counts. Returns 0 when every shard
// was merged, none had running runs or tunings, nothing conflicted and every run of the output is
// done; 1 otherwise (merge again once the shards are complete: nothing is merged twice); 2 bad
// input; 3 storage failed.
int runMergeCommand(const MergeOptions& options);

}  // namespace stairlab
