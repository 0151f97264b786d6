// `stairlab slurm`: a sweep as a Slurm job array. Writes, beside the results database DB, the
// folder DB-stem.slurm/ with array.sbatch (task I of K runs `stairlab sweep --shard I/K` into
// shards/shard-I.db), merge.sbatch (`stairlab merge DB shards...`) and submit.sh (submits both,
// the merge with --dependency=afterany on the array). --submit submits them; --wait polls squeue
// until both jobs have left the queue and reads the outcome from DB, not from sacct (which many
// clusters disable). The scripts use absolute paths only: on a real cluster the repository,
// build and DB folder must be on a filesystem every node shares.
#pragma once

#include <string>
#include <vector>

namespace stairlab {

struct SlurmOptions {
  std::string experiment_path;    // the experiment file (YAML)
  std::vector<std::string> args;  // key=value words, as for `stairlab sweep`
  std::string db_path;            // the merged results database
  int tasks = 0;                  // K, array tasks (shards), 1 .. the sweep's points
  int max_parallel = 0;           // M: at most M tasks at once (--array=0-(K-1)%M); 0 = no limit
  std::string partition;          // sbatch --partition; empty = the cluster's default
  std::string time;               // sbatch --time per task and for the merge ("30", "2:00:00", "1-0"); empty = default
  int cpus_per_task = 1;          // sbatch --cpus-per-task, and the sweep's --jobs in each task
  bool retry_failed = false;      // the tasks' sweeps run errored runs again (sweep --retry-failed)
  bool submit = false;            // run submit.sh's two sbatch calls
  bool wait = false;              // after --submit: wait for both jobs, exit status from DB
  double poll_s = 2.0;            // squeue polling period of --wait [s]
  std::string executable;         // the stairlab binary the scripts run; empty = this process's
};

// What `stairlab slurm` wrote (absolute paths) and the sweep's size.
struct SlurmLayout {
  std::string folder, array_script, merge_script, submit_script, shards_folder, logs_folder;
  std::vector<std::string> shard_paths;  // shard-0.db .. shard-(K-1).db
  std::string name;                       // the experiment's
  std::vector<std::string> config_hashes;  // of every distinct run of the whole sweep
};

// Plans (validates) the sweep, then writes the three scripts. Throws std::invalid_argument naming
// `command line` or the experiment file on bad input, before anything is written.
SlurmLayout writeSlurmScripts(const SlurmOptions& options);

// The command. Returns 0 when the scripts are written (and, with --wait, every run of the sweep
// is done in DB); 1 when some runs failed or are missing after --wait (the counts on stderr; rerun
// the same command to resume); 2 on bad input or when sbatch refuses a job.
int runSlurmCommand(const SlurmOptions& options);

}  // namespace stairlab
