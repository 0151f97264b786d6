#include "runner/sweep/SweepCommand.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "runner/common/CommandLineNumber.h"
#include "runner/common/ExitCode.h"
#include "runner/common/FileBytes.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/store/RunQueries.h"
#include "runner/store/StorageReserve.h"
#include "runner/sweep/ChildPool.h"
#include "runner/sweep/RunPlan.h"
#include "runner/sweep/Shard.h"
#include "runner/sweep/SweepProgress.h"

namespace stairlab {
namespace {

// How often points running in another sweep are looked at again.
constexpr auto kRecheckPeriod = std::chrono::milliseconds(500);

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// SIGINT/SIGTERM only set this flag and wake the poll loop through a self-pipe.
volatile std::sig_atomic_t g_stop_signal = 0;
int g_wake_write_fd = -1;

extern "C" void onStopSignal(int signal) {
  const int saved_errno = errno;
  g_stop_signal = signal;
  if (g_wake_write_fd >= 0) {
    const char byte = 1;
    [[maybe_unused]] const ssize_t n = write(g_wake_write_fd, &byte, 1);
  }
  errno = saved_errno;
}

// Installs the handlers for the sweep's lifetime and restores the previous ones after it. SIGPIPE
// is ignored meanwhile: a child that exits before reading its config must not kill the sweep.
class StopSignals {
 public:
  StopSignals() {
    if (pipe2(fds_, O_CLOEXEC | O_NONBLOCK) != 0) throw std::runtime_error(std::string("sweep: pipe: ") + std::strerror(errno));
    g_stop_signal = 0;
    g_wake_write_fd = fds_[1];
    struct sigaction action {};
    action.sa_handler = onStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    sigaction(SIGPIPE, &ignore, &old_pipe_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
    sigaction(SIGPIPE, &old_pipe_, nullptr);
    g_wake_write_fd = -1;
    close(fds_[0]);
    close(fds_[1]);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  int readFd() const { return fds_[0]; }
  void drain() const {
    char buffer[64];
    while (read(fds_[0], buffer, sizeof buffer) > 0) {
    }
  }
  bool stopRequested() const { return g_stop_signal != 0; }

 private:
  int fds_[2] = {-1, -1};
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
  struct sigaction old_pipe_ {};
};

std::string selfExecutable() {
  char buffer[4096];
  const ssize_t n = readlink("/proc/self/exe", buffer, sizeof buffer - 1);
  if (n <= 0) throw std::runtime_error(std::string("sweep: readlink /proc/self/exe: ") + std::strerror(errno));
  return std::string(buffer, static_cast<size_t>(n));
}

std::string lastLine(const std::string& text) {
  size_t end = text.find_last_not_of(" \t\r\n");
  if (end == std::string::npos) return "";
  const size_t begin = text.rfind('\n', end);
  return text.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

// A child's stdout is `stairlab run --json`'s {status: done, params, metrics}; empty when valid,
// else why not.
std::string checkResult(const std::string& out) {
  try {
    const YAML::Node result = YAML::Load(out);
    if (!result.IsMap()) return "unparsable output: not a JSON object";
    if (!result["status"] || result["status"].as<std::string>() != "done") return "unparsable output: no status \"done\"";
    if (!result["metrics"] || !result["metrics"].IsMap()) return "unparsable output: no metrics object";
    return "";
  } catch (const YAML::Exception& e) {
    return std::string("unparsable output: ") + e.what();
  }
}

// Why a child that produced no valid result failed, in one line.
std::string failureReason(const FinishedChild& c) {
  if (c.timed_out) {
    char text[96];
    std::snprintf(text, sizeof text, "timeout: no result within %g s (--run-timeout)", c.timeout_s);
    return text;
  }
  if (WIFEXITED(c.wait_status) && WEXITSTATUS(c.wait_status) == 0) return checkResult(c.out);
  const std::string line = lastLine(c.err);
  if (!line.empty()) return line;
  return WIFSIGNALED(c.wait_status) ? "killed by signal " + std::to_string(WTERMSIG(c.wait_status))
                                    : "exit code " + std::to_string(WEXITSTATUS(c.wait_status));
}

// Done runs of this experiment made by another build than this sweep's: printed, never re-run.
void warnAboutOtherBuilds(ResultsDatabase& db, int64_t experiment, const Provenance& p) {
  for (const OtherBuildRuns& other : doneRunsOfOtherBuilds(db, experiment, p))
    std::fprintf(stderr,
                 "sweep: %lld done runs of this experiment were made by git %s, binary %s (this sweep: git %s, binary %s);"
                 " they count as done: `stairlab runs %s` lists them\n",
                 static_cast<long long>(other.count), other.git_commit.substr(0, 12).c_str(),
                 other.binary_sha256.empty() ? "unknown" : other.binary_sha256.substr(0, 12).c_str(),
                 p.git_commit.substr(0, 12).c_str(),
                 p.binary_sha256.empty() ? "unknown" : p.binary_sha256.substr(0, 12).c_str(), db.path().c_str());
}

// `running` rows of another host, taken to be dead: a shard's database has one writer, its array
// task, so they are an earlier attempt of that task on another node (or the user said so with
// --reclaim-other-hosts). They are marked interrupted and run again.
void interruptOtherHostsRuns(ResultsDatabase& db, int64_t experiment, const std::string& host) {
  const std::vector<int64_t> ids = runningRunsOfOtherHosts(db, experiment, host);
  if (ids.empty()) return;
  db.interruptRuns(ids);
  std::fprintf(stderr, "sweep: %zu runs left running by another host in this database are run again\n", ids.size());
}

// Once, when points wait for `running` rows of other hosts: which hosts, and the way out.
void explainOtherHostsWait(ResultsDatabase& db, int64_t experiment, const std::string& host) {
  const auto held = otherHostsHoldingRuns(db, experiment, host);
  if (held.empty()) return;
  std::string hosts;
  for (const auto& [name, count] : held) hosts += (hosts.empty() ? "" : ", ") + name + " (" + std::to_string(count) + ")";
  std::fprintf(stderr,
               "sweep: waiting for runs another host holds as running: %s; if that sweep is gone, rerun with "
               "--reclaim-other-hosts\n",
               hosts.c_str());
}

// The summary line and the exit code.
int summarise(const std::string& name, SweepSummary& s, bool interrupted, int waiting) {
  const int elsewhere = waiting;
  std::fprintf(stderr, "%s: %d runs: %d done (%d now, %d earlier; %d of those now fell), %d failed, %d interrupted, %d not started",
               name.c_str(), s.total, s.done, s.executed, s.done - s.executed, s.fell, s.failed, s.interrupted, s.not_started);
  if (elsewhere > 0) std::fprintf(stderr, ", %d running elsewhere", elsewhere);
  if (s.timed_out > 0) std::fprintf(stderr, ", %d timed out", s.timed_out);
  std::fprintf(stderr, "; %.2f s, database %.3f s (%.1f%%)\n", s.wall_s, s.database_s,
               s.wall_s > 0.0 ? 100.0 * s.database_s / s.wall_s : 0.0);
  if (interrupted) {
    std::fprintf(stderr, "interrupted: rerun the same command to resume\n");
    return kExitInterrupted;
  }
  if (s.failed > 0) {
    std::fprintf(stderr, "%d runs failed\n", s.failed);
    return kExitSomeRunsFailed;
  }
  if (s.done != s.total) {
    std::fprintf(stderr, "%d runs not done\n", s.total - s.done);
    return kExitSomeRunsFailed;
  }
  return kExitDone;
}

// Adds the wall time of one database call to the summary.
template <class F>
auto timedCall(SweepSummary& s, F&& call) {
  const auto start = Clock::now();
  struct Add {
    SweepSummary& s;
    Clock::time_point start;
    ~Add() { s.database_s += secondsSince(start); }
  } add{s, start};
  return call();
}

// Runs the planned points through the child pool into the database: claims, starts, records,
// waits for points another sweep holds, and stops on a signal, --fail-fast or a storage failure.
class SweepExecution {
 public:
  SweepExecution(const SweepOptions& options, const RunPlan& plan, const std::string& executable, int jobs,
                 ResultsDatabase& db, StorageReserve& reserve, int64_t experiment, SweepSummary& s)
      : options_(options), name_(plan.name), runs_(plan.runs), executable_(executable), jobs_(jobs), db_(db),
        reserve_(reserve), experiment_(experiment), s_(s), pool_(signals_.readFd()), progress_(s.total) {}

  // Returns the exit code.
  int run(Clock::time_point t0) {
    try {
      loop();
    } catch (const ResultsDatabaseError& e) {
      if (!e.storageFailed()) {
        abandonInFlight();
        throw;
      }
      return storageFailed(e);
    } catch (...) {
      abandonInFlight();
      throw;
    }
    progress_.end(s_);
    s_.not_started = static_cast<int>(runs_.size() - next_);
    s_.wall_s = secondsSince(t0);
    return summarise(name_, s_, interrupted_, static_cast<int>(waiting_.size()));
  }

 private:
  int inFlight() const { return static_cast<int>(pool_.size()); }
  int waiting() const { return static_cast<int>(waiting_.size()); }
  bool stopping() const { return interrupted_ || fail_stop_; }
  template <class F>
  auto timed(F&& call) {
    return timedCall(s_, std::forward<F>(call));
  }

  void loop() {
    while (true) {
      if (signals_.stopRequested() && !interrupted_) {
        interrupted_ = true;
        pool_.terminateAll();
      }
      while (!stopping() && inFlight() < jobs_ && next_ < runs_.size()) {
        const size_t index = next_++;
        if (!claimAndStart(index, false)) waiting_.push_back(index);
        progress_.update(s_, inFlight(), waiting(), "");
      }
      if (!explained_wait_ && next_ >= runs_.size() && !waiting_.empty()) {
        explained_wait_ = true;
        timed([&] { explainOtherHostsWait(db_, experiment_, db_.provenance().host); });
      }
      recheckWaiting();
      if (pool_.size() == 0 && (stopping() || (next_ >= runs_.size() && waiting_.empty()))) return;
      for (const FinishedChild& c : pool_.poll(100)) record(c);
      signals_.drain();
      progress_.update(s_, inFlight(), waiting(), "");
    }
  }

  // Points of another sweep: done or failed there, or run here once that sweep is gone.
  void recheckWaiting() {
    if (stopping() || next_ < runs_.size() || waiting_.empty() || inFlight() >= jobs_ ||
        Clock::now() - last_recheck_ < kRecheckPeriod)
      return;
    last_recheck_ = Clock::now();
    for (size_t n = waiting_.size(); n > 0 && inFlight() < jobs_; --n) {
      const size_t index = waiting_.front();
      waiting_.pop_front();
      if (!claimAndStart(index, true)) waiting_.push_back(index);
    }
    progress_.update(s_, inFlight(), waiting(), "");
  }

  // Claims point `index` and starts its child; false when another live sweep runs it. A point
  // skipped for another reason is counted (`recheck`: a waited-for point, never retried here).
  bool claimAndStart(size_t index, bool recheck) {
    const PlannedRun& run = runs_[index];
    const RunClaim claim = timed([&] {
      return db_.claimRun(experiment_, run.config_hash, storedConfigJson(run), run.seed, options_.retry_failed && !recheck,
                          *run.assets);
    });
    if (claim.action == RunClaim::Action::kSkip) {
      if (claim.previous_status == "running") return false;
      ++s_.skipped;
      if (claim.previous_status == "done") ++s_.done;
      if (claim.previous_status == "error") ++s_.failed;
      return true;
    }
    const double timeout = options_.run_timeout_s > 0.0 ? options_.run_timeout_s : defaultRunTimeout(run);
    try {
      pool_.start(index, {executable_, "run", "--resolved", "-", "--json"}, runDocument(name_, run), timeout);
    } catch (const std::exception& e) {
      timed([&] {
        db_.failRun(claim.run_id, e.what());
        return 0;
      });
      ++s_.failed;
      if (options_.fail_fast) fail_stop_ = true;
      return true;
    }
    run_of_[index] = claim.run_id;
    progress_.started();
    return true;
  }

  void record(const FinishedChild& c) {
    const PlannedRun& run = runs_[c.tag];
    const int64_t run_id = run_of_.at(c.tag);
    const std::string error = failureReason(c);
    timed([&] {
      if (error.empty()) {
        db_.finishRun(run_id, c.out);
      } else if (c.stopped) {
        db_.interruptRun(run_id);
      } else {
        db_.failRun(run_id, error);
      }
      return 0;
    });
    run_of_.erase(c.tag);
    if (error.empty()) {
      ++s_.done;
      ++s_.executed;
      const std::string outcome = runOutcomeText(c.out);
      if (outcome != "done") ++s_.fell;
      progress_.runFinished();
      progress_.update(s_, inFlight(), waiting(), run.description + ": " + outcome);
    } else if (c.stopped) {
      ++s_.interrupted;
      progress_.update(s_, inFlight(), waiting(), run.description + ": interrupted");
    } else {
      ++s_.failed;
      if (c.timed_out) ++s_.timed_out;
      progress_.runFinished();
      progress_.failed(s_, inFlight(), waiting(), run.description, error);
      if (options_.fail_fast) fail_stop_ = true;
    }
  }

  std::vector<int64_t> inFlightRuns() const {
    std::vector<int64_t> ids;
    for (const auto& [index, run_id] : run_of_) ids.push_back(run_id);
    return ids;
  }

  // The database cannot take the next write (disk full, I/O error): stop the children, give the
  // reserve back and mark what was in flight interrupted, the last write attempted.
  int storageFailed(const ResultsDatabaseError& e) {
    pool_.killAll();
    reserve_.release();
    std::string marked = "the runs in flight are marked interrupted";
    try {
      db_.interruptRuns(inFlightRuns());
    } catch (const ResultsDatabaseError&) {
      marked = "the runs in flight stay 'running' (the next sweep reclaims them: their process is gone)";
    }
    progress_.end(s_);
    std::fprintf(stderr, "stairlab: storage failed: %s; %s\n", e.what(), marked.c_str());
    return kExitStorageFailed;
  }

  void abandonInFlight() {
    pool_.killAll();
    for (const int64_t run_id : inFlightRuns()) {
      try {
        db_.interruptRun(run_id);
      } catch (...) {
      }
    }
    progress_.end(s_);
  }

  const SweepOptions& options_;
  const std::string& name_;
  const std::vector<PlannedRun>& runs_;
  const std::string& executable_;
  const int jobs_;
  ResultsDatabase& db_;
  StorageReserve& reserve_;
  const int64_t experiment_;
  SweepSummary& s_;
  StopSignals signals_;
  ChildPool pool_;
  SweepProgress progress_;
  std::map<size_t, int64_t> run_of_;  // point index -> run id, for the children in flight
  size_t next_ = 0;
  std::deque<size_t> waiting_;        // points another live sweep is running
  bool explained_wait_ = false;       // the other hosts' hold has been reported
  Clock::time_point last_recheck_ = Clock::now();
  bool interrupted_ = false, fail_stop_ = false;
};

void checkOptions(const SweepOptions& options) {
  if (options.experiment_path.empty()) throw std::invalid_argument("sweep: expected an experiment file");
  requireJobCount("--jobs", options.jobs);
  checkRunTimeout(options.run_timeout_s);
  if (!options.dry_run && options.db_path.empty()) throw std::invalid_argument("sweep: --db: expected a results database path");
}

std::string joinWords(const std::vector<std::string>& words) {
  std::string text;
  for (const std::string& w : words) text += (text.empty() ? "" : " ") + w;
  return text;
}

void printDryRun(const RunPlan& plan) {
  const size_t shown = std::min<size_t>(plan.runs.size(), kCountedRunsKept);
  std::printf("%s: %d runs (%s)\n", plan.name.c_str(), plan.planned, plan.mode.c_str());
  if (!plan.fixed_overrides.empty()) std::printf("  every run: %s\n", joinWords(plan.fixed_overrides).c_str());
  for (size_t i = 0; i < shown; ++i) std::printf("  %s\n", plan.runs[i].description.c_str());
  if (static_cast<size_t>(plan.planned) > shown) std::printf("  ... and %zu more\n", plan.planned - shown);
  std::fflush(stdout);
}

int sweep(const SweepOptions& options, SweepSummary& s, Clock::time_point t0) {
  checkOptions(options);
  // Everything is validated before the database is opened.
  const Shard shard = options.shard.empty() ? Shard{} : parseShard(options.shard);
  const PlanDetail detail = !options.dry_run ? PlanDetail::kConfigs
                            : options.dry_run_hashes ? PlanDetail::kHashes : PlanDetail::kCount;
  const RunPlan plan = planRuns(options.experiment_path, options.args, detail, shard, options.dry_run ? 1.0 : 0.0);
  s.total = plan.planned;
  if (shard.active())
    std::fprintf(stderr, "sweep: shard %d/%d: %d of the sweep's %d points\n", shard.index, shard.count, plan.planned,
                 plan.points);
  if (detail == PlanDetail::kCount && plan.planned > 1)
    std::fprintf(stderr, "sweep: dry run: points validated and counted; repeated configs are looked for with --hashes\n");
  if (plan.duplicates > 0)
    std::fprintf(stderr, "sweep: %d points repeat an earlier point's resolved config; each config runs once\n", plan.duplicates);
  if (options.dry_run) {
    printDryRun(plan);
    return kExitDone;
  }

  const std::string executable = sweepExecutable(options);
  ExperimentInfo info;
  info.name = plan.name;
  info.file_path = options.experiment_path;
  info.file_content = readExperimentText(options.experiment_path);  // file_hash left empty: the database hashes it

  const std::filesystem::path parent = std::filesystem::path(options.db_path).parent_path();
  if (!parent.empty() && !std::filesystem::exists(parent)) std::filesystem::create_directories(parent);
  ResultsDatabase db = timedCall(s, [&] { return ResultsDatabase::open(options.db_path); });
  StorageReserve reserve(options.db_path, StorageReserve::kDefaultBytes);
  const Provenance provenance = currentProvenance(executable);
  db.setProvenance(provenance);
  const int64_t experiment = timedCall(s, [&] {
    const int64_t id = db.ensureExperiment(info);
    warnAboutOtherBuilds(db, id, provenance);
    if (shard.active() || options.reclaim_other_hosts) interruptOtherHostsRuns(db, id, provenance.host);
    return id;
  });
  const int jobs = options.jobs > 0 ? options.jobs : std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
  if (!plan.fixed_overrides.empty())  // once the database is open: bad input stays one line
    std::fprintf(stderr, "sweep: every run: %s\n", joinWords(plan.fixed_overrides).c_str());
  SweepExecution execution(options, plan, executable, jobs, db, reserve, experiment, s);
  return execution.run(t0);
}

}  // namespace

std::string readExperimentText(const std::string& path) {
  std::optional<std::string> text = readFileBytes(path);
  if (!text) throw std::invalid_argument(path + ": cannot read the experiment file");
  return std::move(*text);
}


std::string sweepExecutable(const SweepOptions& options) {
  const std::string executable = options.executable.empty() ? selfExecutable() : options.executable;
  if (access(executable.c_str(), X_OK) != 0) throw std::invalid_argument("sweep: " + executable + ": not an executable");
  return executable;
}

int runPlannedSweep(const SweepOptions& options, const RunPlan& plan, ResultsDatabase& db, int64_t experiment,
                    SweepSummary& summary) {
  const auto t0 = Clock::now();
  summary = SweepSummary{};
  summary.total = static_cast<int>(plan.runs.size());
  const std::string executable = sweepExecutable(options);
  const int jobs = options.jobs > 0 ? options.jobs : std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
  StorageReserve reserve(db.path(), StorageReserve::kDefaultBytes);
  SweepExecution execution(options, plan, executable, jobs, db, reserve, experiment, summary);
  return execution.run(t0);
}

int runSweepCommand(const SweepOptions& options, SweepSummary& summary) {
  const auto t0 = Clock::now();
  summary = SweepSummary{};
  try {
    return sweep(options, summary, t0);
  } catch (const ResultsDatabaseError& e) {
    summary.wall_s = secondsSince(t0);
    std::fflush(stdout);
    std::fprintf(stderr, "stairlab: %s%s\n", e.storageFailed() ? "storage failed: " : "", e.what());
    return e.storageFailed() ? kExitStorageFailed : kExitBadInput;
  } catch (const std::bad_alloc&) {
    return exitOutOfMemory();
  } catch (const std::exception& e) {
    summary.wall_s = secondsSince(t0);
    std::fflush(stdout);
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return kExitBadInput;
  }
}

void checkRunTimeout(double run_timeout_s) {
  if (run_timeout_s != 0.0) requireWallClockSeconds("--run-timeout", run_timeout_s, ", or 0 for 20 x the simulated time + 60 s");
}

int runSweepCommand(const SweepOptions& options) {
  SweepSummary summary;
  return runSweepCommand(options, summary);
}

}  // namespace stairlab
