// `stairlab sweep`: runs every point of an experiment's sweep, each in its own `stairlab run
// --resolved -` child process (at most `jobs` at once) fed the config the parent resolved, and
// records them in a results database. The parent is the database's only writer; a run is claimed
// before it starts, so a killed or interrupted sweep resumes where it stopped when started again
// with the same arguments. Three seams: RunPlan (plan the runs; a sweep streams them, RunStream,
// so its memory does not grow with the number of points), ChildPool (the children), SweepProgress
// and the summary here.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace stairlab {

struct SweepOptions {
  std::string experiment_path;    // the experiment file (YAML)
  std::vector<std::string> args;  // command-line words key=value: sweep axes and fixed overrides
  std::string db_path;            // results database (created with its parent directory if absent)
  int jobs = 0;                   // child processes at once; 0 = hardware cores
  bool dry_run = false;           // print the number of runs and the first points; no database
  bool dry_run_hashes = false;    // the dry run also resolves and hashes each point (finds repeats)
  bool retry_failed = false;      // run again points whose earlier run ended in error
  bool fail_fast = false;         // start no run after the first error; running ones finish
  std::string executable;         // the stairlab binary run by the children; empty = this process's
  double run_timeout_s = 0.0;     // wall-clock limit of one run; 0 = 20 x its simulated time + 60 s
  std::string shard;              // "I/N" or "slurm" (runner/sweep/Shard.h): run only that slice; empty = all
  bool reclaim_other_hosts = false;  // runs left `running` by another host are run again (that host is gone)
};

// What a sweep did. Counts are over the sweep's points: done = completed now or earlier.
struct SweepSummary {
  int total = 0;
  int done = 0;         // status done at the end (executed + skipped as already done)
  int executed = 0;     // completed by this invocation
  int fell = 0;         // of the executed: runs whose result is a fall (a result, not a failure)
  int skipped = 0;      // not run now: already done, failed earlier without --retry-failed, or run by
                        // another sweep while this one waited for it
  int failed = 0;       // status error at the end (now or earlier)
  int timed_out = 0;    // of the failed: stopped by the run timeout now
  int interrupted = 0;  // stopped by SIGINT/SIGTERM
  int not_started = 0;  // never claimed (after an interrupt or --fail-fast)
  double wall_s = 0.0;      // whole command, validation included
  double database_s = 0.0;  // time spent inside ResultsDatabase calls
};

// The command. Every point's config is loaded (validated) before the database is opened, so bad
// input leaves it untouched. Progress goes to stderr: one updating line on a terminal, one line per
// finished run otherwise; the summary ends it. Points another live sweep is running are waited
// for (and run here if that sweep dies). A run past its time limit is stopped and stored as an
// error "timeout: ...". Returns the exit code: 0 when every point is done, 1 when some failed
// ("N runs failed"), 2 on bad input or a bad database (one line on stderr), 3 when the database's
// storage failed (disk full, I/O error; the runs in flight are marked interrupted), 130 after
// SIGINT/SIGTERM (children get SIGTERM; their runs are marked interrupted).
// With fail_fast, the first error stops the start of new runs; the running children are let finish
// and recorded, the points never started stay unclaimed for a later resume.
// With a shard, only its slice runs, and its database is taken to have that shard's task as its
// one writer: runs left `running` by another host (an earlier attempt of the task, on another
// node) are marked interrupted and run again.
// Without one, a `running` row of another host (a database on a shared file system) is waited
// for, since this host cannot tell whether that process lives; the sweep says so once, and
// reclaim_other_hosts runs such rows again as a shard does.
int runSweepCommand(const SweepOptions& options);

// Refuses (CommandLineError, exit 2) a run_timeout_s that is neither 0 (the default limit) nor a
// positive finite number of seconds up to a week: --run-timeout of sweep and tune.
void checkRunTimeout(double run_timeout_s);
int runSweepCommand(const SweepOptions& options, SweepSummary& summary);

struct RunPlan;
class ResultsDatabase;
// The execution half of the command for runs planned elsewhere (`stairlab tune` evaluates one
// point over its scenes this way): `plan`'s runs into `db` under the experiment row `experiment`,
// with the caller's provenance already set on `db`; claims, skips done runs, reclaims dead ones,
// prints the progress and the summary line. Returns the exit code as runSweepCommand does;
// throws ResultsDatabaseError (as the command would report it) and std::invalid_argument.
int runPlannedSweep(const SweepOptions& options, const RunPlan& plan, ResultsDatabase& db, int64_t experiment,
                    SweepSummary& summary);
// The binary the children run: options.executable, else this process's; throws when not executable.
std::string sweepExecutable(const SweepOptions& options);

// The experiment file's bytes, as the database stores them (std::invalid_argument when unreadable).
std::string readExperimentText(const std::string& path);

}  // namespace stairlab
