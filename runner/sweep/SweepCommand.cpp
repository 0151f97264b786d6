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
#include <functional>
#include <map>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "runner/common/CommandLineNumber.h"
#include "runner/common/ExitCode.h"
#include "runner/common/FileBytes.h"
#include "runner/common/JoinWords.h"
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

// Runs the points handed to it through the child pool into the database: claims, starts,
// records, waits for points another sweep holds, and stops on a signal, --fail-fast or a storage
// failure. The points come one at a time (offer(), from a RunStream or a plan's list): only the
// runs in flight and those another sweep holds are kept.
class SweepExecution {
 public:
  SweepExecution(const SweepOptions& options, const std::string& name, const std::string& executable, int jobs,
                 ResultsDatabase& db, StorageReserve& reserve, int64_t experiment, SweepSummary& s)
      : options_(options), name_(name), executable_(executable), jobs_(jobs), db_(db), reserve_(reserve),
        experiment_(experiment), s_(s), pool_(signals_.readFd()) {}

  // `feed` hands every point to offer() (stopping when it returns false). Returns the exit code.
  int run(Clock::time_point t0, const std::function<void()>& feed) {
    try {
      feed();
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
    s_.not_started = std::max(0, s_.total - offered_);
    s_.wall_s = secondsSince(t0);
    return summarise(name_, s_, interrupted_, static_cast<int>(waiting_.size()));
  }

  // The next point: claimed and started once a job slot is free (the children meanwhile polled
  // and recorded), or skipped. False when the sweep stops (signal, --fail-fast): the point and
  // those after it are not started.
  bool offer(PlannedRun&& run) {
    // Points skipped in a row (done earlier) take no slot: the children are still looked at every
    // 100 ms meanwhile, so their results are recorded and their time limits kept.
    if (inFlight() > 0 && Clock::now() - last_poll_ >= std::chrono::milliseconds(100)) pollChildren(0);
    while (true) {
      checkStopSignal();
      if (stopping()) return false;
      recheckWaiting();
      if (inFlight() < jobs_) break;
      pollChildren(100);
    }
    ++offered_;
    if (!claimAndStart(run, false)) waiting_.push_back(std::move(run));
    progress_.update(s_, inFlight(), waiting(), "");
    return !stopping();
  }

 private:
  int inFlight() const { return static_cast<int>(pool_.size()); }
  int waiting() const { return static_cast<int>(waiting_.size()); }
  bool stopping() const { return interrupted_ || fail_stop_; }
  template <class F>
  auto timed(F&& call) {
    return timedCall(s_, std::forward<F>(call));
  }

  void checkStopSignal() {
    if (signals_.stopRequested() && !interrupted_) {
      interrupted_ = true;
      pool_.terminateAll();
    }
  }

  void pollChildren(int wait_ms) {
    for (const FinishedChild& c : pool_.poll(wait_ms)) record(c);
    last_poll_ = Clock::now();
    signals_.drain();
    progress_.update(s_, inFlight(), waiting(), "");
  }

  // After the last point: waits for the children and for the points other sweeps hold.
  void loop() {
    while (true) {
      checkStopSignal();
      if (!explained_wait_ && !stopping() && !waiting_.empty()) {
        explained_wait_ = true;
        timed([&] { explainOtherHostsWait(db_, experiment_, db_.provenance().host); });
      }
      recheckWaiting();
      if (pool_.size() == 0 && (stopping() || waiting_.empty())) return;
      pollChildren(100);
    }
  }

  // Points of another sweep: done or failed there, or run here once that sweep is gone. Looked
  // at while points are still being offered too, so that two sweeps of one file, each passing
  // the points the other runs, hold only those the other runs now, not all it ever ran.
  void recheckWaiting() {
    if (stopping() || waiting_.empty() || inFlight() >= jobs_ || Clock::now() - last_recheck_ < kRecheckPeriod) return;
    last_recheck_ = Clock::now();
    for (size_t n = waiting_.size(); n > 0 && inFlight() < jobs_; --n) {
      PlannedRun run = std::move(waiting_.front());
      waiting_.pop_front();
      if (!claimAndStart(run, true)) waiting_.push_back(std::move(run));
    }
    progress_.update(s_, inFlight(), waiting(), "");
  }

  // Claims `run` and starts its child; false when another live sweep runs it. A point skipped
  // for another reason is counted (`recheck`: a waited-for point, never retried here).
  bool claimAndStart(const PlannedRun& run, bool recheck) {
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
    const size_t tag = next_tag_++;
    try {
      pool_.start(tag, {executable_, "run", "--resolved", "-", "--json"}, runDocument(name_, run), timeout);
    } catch (const std::exception& e) {
      timed([&] {
        db_.failRun(claim.run_id, e.what());
        return 0;
      });
      ++s_.failed;
      if (options_.fail_fast) fail_stop_ = true;
      return true;
    }
    in_flight_[tag] = InFlight{run.description, claim.run_id};
    progress_.started();
    return true;
  }

  void record(const FinishedChild& c) {
    const auto found = in_flight_.find(c.tag);
    const InFlight run = found->second;
    const std::string error = failureReason(c);
    timed([&] {
      if (error.empty()) {
        db_.finishRun(run.run_id, c.out);
      } else if (c.stopped) {
        db_.interruptRun(run.run_id);
      } else {
        db_.failRun(run.run_id, error);
      }
      return 0;
    });
    in_flight_.erase(found);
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
    for (const auto& [tag, run] : in_flight_) ids.push_back(run.run_id);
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

  struct InFlight {
    std::string description;
    int64_t run_id = 0;
  };

  const SweepOptions& options_;
  const std::string& name_;
  const std::string& executable_;
  const int jobs_;
  ResultsDatabase& db_;
  StorageReserve& reserve_;
  const int64_t experiment_;
  SweepSummary& s_;
  StopSignals signals_;
  ChildPool pool_;
  SweepProgress progress_;
  std::map<size_t, InFlight> in_flight_;  // child tag -> its run, for the children in flight
  size_t next_tag_ = 0;
  int offered_ = 0;                       // points handed to offer() and claimed (or skipped)
  std::deque<PlannedRun> waiting_;        // points another live sweep is running
  bool explained_wait_ = false;           // the other hosts' hold has been reported
  Clock::time_point last_recheck_ = Clock::now();
  Clock::time_point last_poll_ = Clock::now();
  bool interrupted_ = false, fail_stop_ = false;
};

void checkOptions(const SweepOptions& options) {
  if (options.experiment_path.empty()) throw std::invalid_argument("sweep: expected an experiment file");
  requireJobCount("--jobs", options.jobs);
  checkRunTimeout(options.run_timeout_s);
  if (!options.dry_run && options.db_path.empty()) throw std::invalid_argument("sweep: --db: expected a results database path");
}

void printDryRun(const RunPlan& plan) {
  const size_t shown = std::min<size_t>(plan.runs.size(), kCountedRunsKept);
  std::printf("%s: %d runs (%s)\n", plan.name.c_str(), plan.planned, plan.mode.c_str());
  if (!plan.fixed_overrides.empty()) std::printf("  every run: %s\n", joinWords(plan.fixed_overrides).c_str());
  for (size_t i = 0; i < shown; ++i) std::printf("  %s\n", plan.runs[i].description.c_str());
  if (static_cast<size_t>(plan.planned) > shown) std::printf("  ... and %zu more\n", plan.planned - shown);
  std::fflush(stdout);
}

// A real sweep streams its points (RunStream): validated all first, then resolved, hashed and
// claimed one at a time. A dry run plans them (kCount, or kHashes to find repeated configs).
int sweep(const SweepOptions& options, SweepSummary& s, Clock::time_point t0) {
  checkOptions(options);
  // Everything is validated before the database is opened.
  const Shard shard = options.shard.empty() ? Shard{} : parseShard(options.shard);
  std::optional<RunStream> stream;
  RunPlan dry_plan;
  if (options.dry_run) {
    dry_plan = planRuns(options.experiment_path, options.args, options.dry_run_hashes ? PlanDetail::kHashes : PlanDetail::kCount,
                        shard, 1.0);
  } else {
    stream.emplace(options.experiment_path, options.args, shard);
  }
  const RunPlan& plan = options.dry_run ? dry_plan : stream->validate();
  s.total = plan.planned;
  if (shard.active())
    std::fprintf(stderr, "sweep: shard %d/%d: %d of the sweep's %d points\n", shard.index, shard.count, plan.planned,
                 plan.points);
  if (options.dry_run && !options.dry_run_hashes && plan.planned > 1)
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
  const int planned = plan.planned;
  SweepExecution execution(options, plan.name, executable, jobs, db, reserve, experiment, s);
  const int code = execution.run(t0, [&] {
    stream->forEachRun([&](PlannedRun&& run) {
      s.total = planned - stream->duplicates();  // repeats are found as the points come
      return execution.offer(std::move(run));
    });
    s.total = planned - stream->duplicates();
  });
  if (stream->duplicates() > 0)
    std::fprintf(stderr, "sweep: %d points repeated an earlier point's resolved config; each config ran once\n",
                 stream->duplicates());
  return code;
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
  SweepExecution execution(options, plan.name, executable, jobs, db, reserve, experiment, summary);
  return execution.run(t0, [&] {
    for (const PlannedRun& run : plan.runs)
      if (!execution.offer(PlannedRun(run))) break;
  });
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
    // Out of memory is the machine's limit, not bad input (the runs in flight are marked interrupted).
    summary.wall_s = secondsSince(t0);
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
