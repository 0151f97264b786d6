// The command lines of the commands that plan and run many runs: sweep (runner/sweep), slurm
// (runner/cluster), tune and push-limit (runner/tune), one registration each.
#include <cstdio>
#include <memory>
#include <string>

#include "runner/cli/Command.h"
#include "runner/cluster/SlurmCommand.h"
#include "runner/common/ExitCode.h"
#include "runner/sweep/SweepCommand.h"
#include "runner/tune/PushLimitCommand.h"
#include "runner/tune/TuneCommand.h"

namespace stairlab {

Command registerSweepCommand(CLI::App& app) {
  CLI::App* sweep = app.add_subcommand("sweep", "Run an experiment's sweep (and command-line axes) in parallel into an SQLite database, resumable");
  auto o = std::make_shared<SweepOptions>();
  sweep->add_option("experiment", o->experiment_path, "experiment file (YAML) with an optional sweep: section")->required();
  sweep->add_option("overrides", o->args,
                    "key=value (fixed) or key=a,b,c / range(a,b,step) / linspace(a,b,n) / logspace(a,b,n) (sweep axes)");
  sweep->add_option("--db", o->db_path, "results database, e.g. results/NAME.db");
  sweep->add_option("--jobs", o->jobs, "parallel runs (default: the number of cores)");
  sweep->add_option("--shard", o->shard, "I/N or slurm: run only the points whose index is I mod N (own --db per shard)");
  CLI::Option* dry_run = sweep->add_flag("--dry-run", o->dry_run,
                                         "validate and count the runs, print the first few, run nothing");
  sweep->add_flag("--hashes", o->dry_run_hashes,
                  "with --dry-run: also resolve and hash every point, so repeated configs count once")
      ->needs(dry_run);
  sweep->add_flag("--retry-failed", o->retry_failed, "run again the points whose run errored");
  sweep->add_flag("--reclaim-other-hosts", o->reclaim_other_hosts,
                  "run again the runs another host left running in this database (that host's sweep is gone)");
  sweep->add_flag("--fail-fast", o->fail_fast, "stop starting runs at the first error");
  sweep->add_option("--run-timeout", o->run_timeout_s,
                    "wall-clock limit of one run in s, stored as error 'timeout' (default: 20 x simulated time + 60 s)");
  return {sweep, [o]() -> int {
            if (o->db_path.empty() && !o->dry_run) {
              std::fprintf(stderr, "stairlab: sweep: --db is required (e.g. --db results/NAME.db)\n");
              return kExitBadInput;
            }
            return runSweepCommand(*o);
          }};
}

Command registerSlurmCommand(CLI::App& app) {
  CLI::App* slurm = app.add_subcommand("slurm", "Write (and --submit) a sweep as a Slurm job array of shards plus a merge job");
  auto o = std::make_shared<SlurmOptions>();
  slurm->add_option("experiment", o->experiment_path, "experiment file (YAML)")->required();
  slurm->add_option("overrides", o->args, "key=value words, as for sweep");
  slurm->add_option("--db", o->db_path, "merged results database; scripts and shards go to DB-stem.slurm/")->required();
  slurm->add_option("--tasks", o->tasks, "array tasks (shards)")->required();
  slurm->add_option("--max-parallel", o->max_parallel, "at most this many tasks at once (0: no limit)");
  slurm->add_option("--partition", o->partition, "sbatch --partition");
  slurm->add_option("--time", o->time, "sbatch --time of each task and of the merge (e.g. 2:00:00)");
  slurm->add_option("--cpus-per-task", o->cpus_per_task, "CPUs per task, = the sweep's --jobs in it")->capture_default_str();
  slurm->add_flag("--retry-failed", o->retry_failed, "the tasks run errored runs again");
  slurm->add_flag("--submit", o->submit, "submit the array and the merge job (sbatch)");
  slurm->add_flag("--wait", o->wait, "with --submit: poll squeue until both end; exit status from the database");
  slurm->add_option("--poll", o->poll_s, "squeue polling period of --wait in s")->capture_default_str();
  return {slurm, [o] { return runSlurmCommand(*o); }};
}

Command registerTuneCommand(CLI::App& app) {
  CLI::App* tune_cmd = app.add_subcommand("tune", "Tune gains with NLopt over the objective's scenes into a results database, resumable");
  struct Options {
    TuneOptions tune;
    int budget = 0;
    CLI::Option* budget_option = nullptr;
  };
  auto o = std::make_shared<Options>();
  tune_cmd->add_option("experiment", o->tune.experiment_path, "experiment file (YAML) with an optional tune: section")->required();
  tune_cmd->add_option("overrides", o->tune.overrides, "fixed overrides key=value of every run");
  tune_cmd->add_option("--db", o->tune.db_path, "results database, e.g. results/NAME.db")->required();
  o->budget_option = tune_cmd->add_option("--budget", o->budget, "objective evaluations at most, >= 1 (default: tune.budget, 40)");
  tune_cmd->add_option("--algorithm", o->tune.algorithm, "NLopt algorithm (default: tune.algorithm, LN_BOBYQA)");
  tune_cmd->add_option("--objective", o->tune.objective_metric,
                       "the metric minimised, or push_impulse_survived_ns (maximise the smallest push limit; default: "
                       "tune.objective.metric)");
  tune_cmd->add_option("--jobs", o->tune.jobs, "parallel runs of one evaluation (default: the number of cores)");
  tune_cmd->add_option("--run-timeout", o->tune.run_timeout_s, "wall-clock limit of one run in s (as sweep)");
  return {tune_cmd, [o] {
            if (o->budget_option->count() > 0) o->tune.budget = o->budget;
            return runTuneCommand(o->tune);
          }};
}

Command registerPushLimitCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "push-limit", "Bisect the largest push impulse survived per direction and noise seed into a results database, resumable");
  auto o = std::make_shared<PushLimitOptions>();
  cmd->add_option("experiment", o->experiment_path, "experiment file (YAML); the push's place: simulation.plant.push_*")->required();
  cmd->add_option("overrides", o->overrides, "fixed overrides key=value of every run");
  cmd->add_option("--db", o->db_path, "results database, e.g. results/NAME.db")->required();
  cmd->add_option("--directions", o->directions, "comma-separated: forward, backward, left, right")->capture_default_str();
  cmd->add_option("--seeds", o->seeds, "simulation.noise_seed values, comma-separated")->capture_default_str();
  cmd->add_option("--max-impulse", o->max_impulse_ns, "top of the bisected range [0, max] in N·s")->capture_default_str();
  cmd->add_option("--tolerance", o->tolerance_ns, "bisection tolerance in N·s")->capture_default_str();
  cmd->add_option("--jobs", o->jobs, "parallel runs of one round (default: the number of cores)");
  cmd->add_option("--run-timeout", o->run_timeout_s, "wall-clock limit of one run in s (as sweep)");
  return {cmd, [o] { return runPushLimitCommand(*o); }};
}

}  // namespace stairlab
