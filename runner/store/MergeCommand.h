// `stairlab merge OUT.db SHARD.db...`: joins the databases of a sweep's shards (one per Slurm
// array task) into one, idempotently (runner/store/ShardMerge.h), and says what is still missing.
#pragma once

#include <string>
#include <vector>

namespace stairlab {

struct MergeOptions {
  std::string out_path;             // the merged database (created with its parent directory if absent)
  std::vector<std::string> shards;  // shard databases, merged in this order
};

// Every existing shard is checked before the output is opened: a file that is not a stairlab
// database of this version is bad input (exit 2, nothing written). A shard file that does not
// exist (its task has not run) is reported and skipped. One line per shard on stderr, each
// conflict on its own line, then the output's run counts. Returns 0 when every shard was merged,
// none had running runs, no metrics conflicted and every run of the output is done; 1 otherwise
// (merge again once the shards are complete: nothing is merged twice); 2 bad input; 3 storage failed.
int runMergeCommand(const MergeOptions& options);

}  // namespace stairlab
