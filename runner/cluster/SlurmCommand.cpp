#include "runner/cluster/SlurmCommand.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <stdexcept>
#include <thread>

#include "runner/common/CommandLineNumber.h"
#include "runner/common/ExitCode.h"
#include "runner/common/OutputFile.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/store/RunQueries.h"
#include "runner/sweep/RunPlan.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

constexpr int kDefaultMaxArraySize = 1001;  // Slurm's default MaxArraySize: indices 0 .. 1000

std::string shellQuoted(const std::string& word) {
  std::string quoted = "'";
  for (const char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// #SBATCH lines take no quoting: paths there must be plain.
void checkPlainPath(const std::string& path, const std::string& what) {
  if (path.find_first_of(" \t\n'\"%$\\`") != std::string::npos)
    throw std::invalid_argument("command line: " + what + " '" + path +
                                "': expected a path without spaces, quotes, %, $, \\ or ` (it goes into #SBATCH lines)");
}

void checkOptions(const SlurmOptions& o) {
  if (o.experiment_path.empty()) throw std::invalid_argument("command line: slurm: expected an experiment file");
  if (o.db_path.empty()) throw std::invalid_argument("command line: slurm: --db: expected a results database path");
  if (o.tasks < 1) throw std::invalid_argument("command line: slurm: --tasks " + std::to_string(o.tasks) + ": expected a count >= 1");
  if (o.max_parallel < 0)
    throw std::invalid_argument("command line: slurm: --max-parallel " + std::to_string(o.max_parallel) +
                                ": expected a count >= 0 (0: no limit)");
  if (o.cpus_per_task < 1)
    throw std::invalid_argument("command line: slurm: --cpus-per-task " + std::to_string(o.cpus_per_task) + ": expected a count >= 1");
  if (!o.partition.empty() && !std::regex_match(o.partition, std::regex("[A-Za-z0-9_.,-]+")))
    throw std::invalid_argument("command line: slurm: --partition '" + o.partition + "': expected a partition name (letters, digits, _ . , -)");
  if (!o.time.empty() && !std::regex_match(o.time, std::regex("UNLIMITED|infinite|([0-9]+-)?[0-9]+(:[0-9]{1,2}){0,2}")))
    throw std::invalid_argument("command line: slurm: --time '" + o.time +
                                "': expected minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS");
  if (o.wait && !o.submit) throw std::invalid_argument("command line: slurm: --wait: needs --submit");
  requireWallClockSeconds("--poll", o.poll_s);
}

// A Slurm job name: the experiment's name with anything but [A-Za-z0-9_.-] replaced.
std::string jobName(const std::string& name) {
  std::string out = "stairlab-";
  for (const char c : name) out += std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-' ? c : '_';
  return out;
}

// A script whole or absent (runner/common/OutputFile.h), executable.
void writeScript(const std::string& path, const std::string& text) {
  writeOutputFile(path, text, OutputOptions{.what = "script", .create_folders = true, .mode = 0755});
}

std::string sbatchHeader(const SlurmOptions& o, const std::string& name, const std::string& output, int cpus) {
  std::string text = "#SBATCH --job-name=" + name + "\n#SBATCH --cpus-per-task=" + std::to_string(cpus) +
                     "\n#SBATCH --output=" + output + "\n";
  if (!o.partition.empty()) text += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time.empty()) text += "#SBATCH --time=" + o.time + "\n";
  return text;
}

struct ProcessResult {
  int status = -1;  // exit code; -1 when it could not run or was killed
  std::string out;  // its stdout (stderr is passed through)
};

// Runs argv[0] (looked up in PATH) and collects its stdout.
ProcessResult runProcess(const std::vector<std::string>& argv) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error(std::string("slurm: pipe: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("slurm: fork: ") + std::strerror(errno));
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    std::fprintf(stderr, "slurm: %s: %s\n", argv[0].c_str(), std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  ProcessResult result;
  char buffer[4096];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    result.out.append(buffer, static_cast<size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// `sbatch --parsable` prints "JOBID" or "JOBID;CLUSTER".
std::string submit(const std::vector<std::string>& argv) {
  const ProcessResult r = runProcess(argv);
  const std::string id = r.out.substr(0, r.out.find_first_of(";\n"));
  if (r.status != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw std::invalid_argument("slurm: sbatch refused " + argv.back() + " (exit " + std::to_string(r.status) + ")");
  return id;
}

// Polls squeue until neither job is queued or running any more.
void waitForJobs(const std::string& array_job, const std::string& merge_job, double poll_s) {
  std::string last;
  for (;;) {
    const ProcessResult r = runProcess({"squeue", "--noheader", "--jobs=" + array_job + "," + merge_job, "--format=%i %T"});
    // squeue fails on job ids it no longer knows (purged after MinJobAge): they are gone.
    if (r.status != 0 || r.out.find_first_not_of(" \n") == std::string::npos) return;
    std::map<std::string, int> states;
    int lines = 0;
    for (size_t at = 0; at < r.out.size();) {
      const size_t end = r.out.find('\n', at);
      const std::string line = r.out.substr(at, end == std::string::npos ? std::string::npos : end - at);
      at = end == std::string::npos ? r.out.size() : end + 1;
      const size_t space = line.find(' ');
      if (space == std::string::npos) continue;
      ++states[line.substr(space + 1)];
      ++lines;
    }
    std::string now;
    for (const auto& [state, n] : states) now += (now.empty() ? "" : ", ") + std::to_string(n) + " " + state;
    if (now != last) std::fprintf(stderr, "slurm: %d jobs in the queue: %s\n", lines, now.c_str());
    last = now;
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
}

// The outcome of the sweep, read from the merged database: every planned run done?
int checkOutcome(const SlurmLayout& layout, const std::string& db_path) {
  if (!fs::exists(db_path)) {
    std::fprintf(stderr, "slurm: %s: not written (the merge job failed: see %s)\n", db_path.c_str(), layout.logs_folder.c_str());
    return kExitSomeRunsFailed;
  }
  ResultsDatabase db = ResultsDatabase::openReadOnly(db_path);
  const std::map<std::string, std::string> status_of = runStatusByHash(db);
  int done = 0, failed = 0, other = 0, missing = 0;
  for (const std::string& hash : layout.config_hashes) {
    const auto found = status_of.find(hash);
    if (found == status_of.end()) {
      ++missing;
    } else if (found->second == "done") {
      ++done;
    } else if (found->second == "error") {
      ++failed;
    } else {
      ++other;
    }
  }
  const int total = static_cast<int>(layout.config_hashes.size());
  std::fprintf(stderr, "slurm: %s: %d of %d runs done, %d failed, %d interrupted, %d missing\n", db_path.c_str(), done, total,
               failed, other, missing);
  if (done == total) return kExitDone;
  std::fprintf(stderr, "slurm: task logs in %s; rerun the same command to run the rest (done runs are skipped)\n",
               layout.logs_folder.c_str());
  return kExitSomeRunsFailed;
}

int slurm(const SlurmOptions& o) {
  const SlurmLayout layout = writeSlurmScripts(o);
  const int k = static_cast<int>(layout.shard_paths.size());
  const int runs = static_cast<int>(layout.config_hashes.size());
  std::fprintf(stderr, "slurm: %s: %d runs in %d array tasks (about %d each, --jobs %d per task); scripts in %s\n",
               layout.name.c_str(), runs, k, (runs + k - 1) / k, o.cpus_per_task, layout.folder.c_str());
  if (k > kDefaultMaxArraySize)
    std::fprintf(stderr, "slurm: %d tasks exceed Slurm's default MaxArraySize (%d): check `scontrol show config`\n", k,
                 kDefaultMaxArraySize);
  if (!o.submit) {
    std::printf("%s\n", layout.submit_script.c_str());
    return kExitDone;
  }
  const std::string array_job = submit({"sbatch", "--parsable", layout.array_script});
  const std::string merge_job = submit({"sbatch", "--parsable", "--dependency=afterany:" + array_job, layout.merge_script});
  writeScript(layout.folder + "/jobs.txt", "array " + array_job + "\nmerge " + merge_job + "\n");
  std::printf("array %s\nmerge %s\n", array_job.c_str(), merge_job.c_str());
  std::fflush(stdout);
  std::fprintf(stderr, "slurm: submitted array job %s (%d tasks) and merge job %s (after it); results in %s\n",
               array_job.c_str(), k, merge_job.c_str(), fs::absolute(o.db_path).lexically_normal().c_str());
  if (!o.wait) return kExitDone;
  waitForJobs(array_job, merge_job, o.poll_s);
  return checkOutcome(layout, fs::absolute(o.db_path).lexically_normal().string());
}

}  // namespace

SlurmLayout writeSlurmScripts(const SlurmOptions& o) {
  checkOptions(o);
  const RunPlan plan = planRuns(o.experiment_path, o.args, PlanDetail::kHashes);
  if (o.tasks > plan.points)
    throw std::invalid_argument("command line: slurm: --tasks " + std::to_string(o.tasks) + ": the sweep has " +
                                std::to_string(plan.points) + " points, expected at most that many tasks");
  const std::string executable =
      o.executable.empty() ? fs::read_symlink("/proc/self/exe").string() : fs::absolute(o.executable).lexically_normal().string();
  const fs::path db = fs::absolute(o.db_path).lexically_normal();
  checkPlainPath(db.string(), "--db");
  SlurmLayout layout;
  layout.name = plan.name;
  for (const PlannedRun& run : plan.runs) layout.config_hashes.push_back(run.config_hash);
  layout.folder = (db.parent_path() / (db.stem().string() + ".slurm")).string();
  layout.array_script = layout.folder + "/array.sbatch";
  layout.merge_script = layout.folder + "/merge.sbatch";
  layout.submit_script = layout.folder + "/submit.sh";
  layout.shards_folder = layout.folder + "/shards";
  layout.logs_folder = layout.folder + "/logs";
  const int k = o.tasks;
  for (int i = 0; i < k; ++i) layout.shard_paths.push_back(layout.shards_folder + "/shard-" + std::to_string(i) + ".db");

  std::string sweep_words = shellQuoted(executable) + " sweep " + shellQuoted(fs::absolute(o.experiment_path).lexically_normal().string());
  for (const std::string& word : o.args) sweep_words += " " + shellQuoted(word);
  if (o.retry_failed) sweep_words += " --retry-failed";
  const std::string name = jobName(plan.name);
  const std::string array_range = "0-" + std::to_string(k - 1) + (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : "");

  const std::string array_text =
      "#!/bin/bash\n"
      "# " + plan.name + " as a Slurm job array (written by `stairlab slurm`): task I of " + std::to_string(k) +
      " runs the points whose\n# index is I mod " + std::to_string(k) +
      " into its own database; rerunning a task resumes it (done runs are skipped).\n"
      "#SBATCH --array=" + array_range + "\n" +
      sbatchHeader(o, name, layout.logs_folder + "/task-%A_%a.out", o.cpus_per_task) +
      "set -euo pipefail\n"
      "exec " + sweep_words + " --db \"" + layout.shards_folder + "/shard-${SLURM_ARRAY_TASK_ID}.db\" --shard \"${SLURM_ARRAY_TASK_ID}/" +
      std::to_string(k) + "\" --jobs " + std::to_string(o.cpus_per_task) + "\n";
  const std::string merge_text =
      "#!/bin/bash\n"
      "# Merges the " + std::to_string(k) + " shard databases of " + plan.name +
      " into " + db.string() + " (idempotent; run after the array).\n" +
      sbatchHeader(o, name + "-merge", layout.logs_folder + "/merge-%j.out", 1) +
      "set -euo pipefail\n"
      "shards=()\n"
      "for ((i = 0; i < " + std::to_string(k) + "; i++)); do shards+=(\"" + layout.shards_folder + "/shard-$i.db\"); done\n"
      "exec " + shellQuoted(executable) + " merge " + shellQuoted(db.string()) + " \"${shards[@]}\"\n";
  const std::string submit_text =
      "#!/bin/bash\n"
      "# Submits the array, then the merge job, which starts once every task has ended (whatever its exit status).\n"
      "set -euo pipefail\n"
      "array=$(sbatch --parsable " + shellQuoted(layout.array_script) + ")\n"
      "merge=$(sbatch --parsable --dependency=afterany:\"${array%%;*}\" " + shellQuoted(layout.merge_script) + ")\n"
      "printf 'array %s\\nmerge %s\\n' \"${array%%;*}\" \"${merge%%;*}\" | tee " + shellQuoted(layout.folder + "/jobs.txt") + "\n";

  fs::create_directories(layout.shards_folder);
  fs::create_directories(layout.logs_folder);
  writeScript(layout.array_script, array_text);
  writeScript(layout.merge_script, merge_text);
  writeScript(layout.submit_script, submit_text);
  return layout;
}

int runSlurmCommand(const SlurmOptions& options) {
  try {
    return slurm(options);
  } catch (const ResultsDatabaseError& e) {
    std::fprintf(stderr, "stairlab: slurm: %s\n", e.what());
    return e.storageFailed() ? kExitStorageFailed : kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    return exitOutOfMemory();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stairlab: slurm: %s\n", e.what());
    return kExitStorageFailed;
  }
}

}  // namespace stairlab
