// `stairlab sweep` end to end: real `stairlab run` children on the one-step Fig. 4 experiment cut to
// 0.5 s of simulation (~0.15 s a run), recorded in temporary results databases. Checks resume,
// dry run, input validation before any write, kill -9 and SIGINT recovery, concurrent sweeps on one
// file, failure recording; prints (never asserts) the --jobs 2 / --jobs 1 throughput and the
// database's share of the wall time.
//
// The stairlab binary is $STAIRLAB_BINARY, else `stairlab` beside this test executable (both live
// in the CMake binary directory).
#include <fcntl.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "runner/common/OutputFields.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/ResolvedConfig.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/sim/ClosedLoop.h"
#include "runner/store/QueryCommands.h"
#include "runner/sweep/RunPlan.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/sweep/SweepCommand.h"
#include "runner/sweep/SweepProgress.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

const std::string kExperiment = std::string(STAIRLAB_SOURCE_DIR) + "/experiments/paper-fig4-com-admittance.yaml";
const char* kShortRun = "simulation.duration_s=0.5";

// Metrics that measure the machine, not the simulation (kWallClock in the field list): excluded
// when comparing two sweeps.
const std::set<std::string> kWallTimeMetrics = [] {
  std::set<std::string> names;
  forEachFieldInfo<ClosedLoopMetrics>([&](const std::string& key, const FieldInfo& info) {
    if (info.wall_clock) names.insert(key);
  });
  return names;
}();

// The metric names `stairlab run --json` promises: the field list's.
const std::vector<std::string> kMetricNames = [] {
  std::vector<std::string> names;
  forEachFieldInfo<ClosedLoopMetrics>([&](const std::string& key, const FieldInfo&) { names.push_back(key); });
  return names;
}();

std::string stairlabBinary() {
  if (const char* env = std::getenv("STAIRLAB_BINARY"); env && *env) return env;
  return (fs::read_symlink("/proc/self/exe").parent_path() / "stairlab").string();
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class SweepCommandTest : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(access(stairlabBinary().c_str(), X_OK), 0)
        << stairlabBinary() << " missing: build the stairlab target first or set STAIRLAB_BINARY";
    char pattern[] = "/tmp/stairlab-sweep-test-XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  SweepOptions options(const std::string& db, std::vector<std::string> args, int jobs = 2) const {
    SweepOptions o;
    o.experiment_path = kExperiment;
    o.args = std::move(args);
    o.db_path = db.empty() ? "" : path(db);
    o.jobs = jobs;
    o.executable = stairlabBinary();
    return o;
  }

  // The Fig. 4 experiment as a grid over `kp` values x com_x in {0, 20} (com_y fixed at 10).
  static std::vector<std::string> grid(const std::string& kp_values, const char* duration = kShortRun) {
    return {"sweep.mode=grid", "stabilizer.dcm.kp=" + kp_values, "stabilizer.admittance.com_x=0,20",
            "stabilizer.admittance.com_y=10", duration};
  }

  // Runs the sweep in a forked process (stderr to `stderr_file`); returns its pid.
  static pid_t forkSweep(const SweepOptions& o, const std::string& stderr_file) {
    std::fflush(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
      const int fd = open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) dup2(fd, STDERR_FILENO);
      const int code = runSweepCommand(o);
      std::fflush(nullptr);
      _exit(code);
    }
    return pid;
  }

  static int waitExitCode(pid_t pid) {
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + WTERMSIG(status);
  }

  // Waits until the database at `db` holds at least `done` done runs (and, with `with_running`, a
  // running one); false after 60 s.
  static bool waitForDone(const std::string& db, int done, bool with_running = false) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      if (fs::exists(db)) {
        try {
          ResultsDatabase r = ResultsDatabase::openReadOnly(db);
          const auto counts = r.query(
              "SELECT (SELECT count(*) FROM runs WHERE status = 'done'), (SELECT count(*) FROM runs WHERE status = "
              "'running')");
          if (std::stoi(counts.rows.at(0).at(0).text) >= done &&
              (!with_running || std::stoi(counts.rows.at(0).at(1).text) > 0))
            return true;
        } catch (const std::exception&) {
          // Not created yet, or schema being written: try again.
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  static std::map<std::string, int> statuses(const std::string& db) {
    ResultsDatabase r = ResultsDatabase::openReadOnly(db);
    std::map<std::string, int> out;
    for (const auto& row : r.query("SELECT status, count(*) FROM runs GROUP BY status").rows)
      out[row[0].text] = std::stoi(row[1].text);
    return out;
  }

  // config_hash -> metric name -> value text, without the wall-time metrics.
  static std::map<std::string, std::map<std::string, std::string>> metricsByHash(const std::string& db) {
    ResultsDatabase r = ResultsDatabase::openReadOnly(db);
    std::map<std::string, std::map<std::string, std::string>> out;
    const auto result = r.query(
        "SELECT runs.config_hash, metrics.name, coalesce(metrics.value_real, metrics.value_text) FROM metrics JOIN runs "
        "ON runs.id = metrics.run_id WHERE runs.status = 'done'");
    for (const auto& row : result.rows)
      if (!kWallTimeMetrics.count(row[1].text)) out[row[0].text][row[1].text] = row[2].text;
    return out;
  }

  // No run is half-written: a done run has every parameter and every promised metric, any other run
  // has neither.
  static void expectNoHalfWrittenRun(const std::string& db) {
    const size_t parameter_count = flattenedParameters(loadExperiment(kExperiment)).size();
    ResultsDatabase r = ResultsDatabase::openReadOnly(db);
    const auto runs = r.query(
        "SELECT id, status, (SELECT count(*) FROM parameters WHERE run_id = runs.id), (SELECT count(*) FROM metrics "
        "WHERE run_id = runs.id) FROM runs");
    for (const auto& row : runs.rows) {
      if (row[1].text == "done") {
        EXPECT_EQ(std::stoul(row[2].text), parameter_count) << "run " << row[0].text;
        for (const std::string& name : kMetricNames) {
          const auto found = r.query("SELECT count(*) FROM metrics WHERE run_id = " + row[0].text + " AND name = '" + name + "'");
          EXPECT_EQ(found.rows.at(0).at(0).text, "1") << "run " << row[0].text << " lacks metric " << name;
        }
      } else {
        EXPECT_EQ(row[2].text, "0") << "run " << row[0].text << " (" << row[1].text << ") has parameters";
        EXPECT_EQ(row[3].text, "0") << "run " << row[0].text << " (" << row[1].text << ") has metrics";
      }
    }
  }

  static void expectUniqueConfigHashes(const std::string& db) {
    ResultsDatabase r = ResultsDatabase::openReadOnly(db);
    EXPECT_TRUE(r.query("SELECT config_hash FROM runs GROUP BY config_hash HAVING count(*) > 1").rows.empty());
  }

  std::string dir_;
};

TEST_F(SweepCommandTest, GridCompletesAndResumeRunsNothingTwice) {
  SweepSummary first;
  ASSERT_EQ(runSweepCommand(options("grid.db", grid("4,5")), first), 0);
  EXPECT_EQ(first.total, 4);
  EXPECT_EQ(first.executed, 4);
  EXPECT_EQ(first.done, 4);
  EXPECT_EQ(statuses(path("grid.db")), (std::map<std::string, int>{{"done", 4}}));

  // The results view: one row per run, with the swept values as typed columns.
  auto results = [&] {
    ResultsDatabase r = ResultsDatabase::openReadOnly(path("grid.db"));
    std::multiset<std::pair<double, double>> points;
    for (const auto& row : r.query("SELECT kp, com_x, com_y FROM results").rows) {
      points.insert({std::stod(row[0].text), std::stod(row[1].text)});
      EXPECT_EQ(std::stod(row[2].text), 10.0);
    }
    return points;
  };
  const std::multiset<std::pair<double, double>> expected = {{4, 0}, {4, 20}, {5, 0}, {5, 20}};
  EXPECT_EQ(results(), expected);
  expectNoHalfWrittenRun(path("grid.db"));

  // Same sweep again: every point skipped, totals are the sweep's totals.
  SweepSummary again;
  ASSERT_EQ(runSweepCommand(options("grid.db", grid("4,5")), again), 0);
  EXPECT_EQ(again.total, 4);
  EXPECT_EQ(again.executed, 0);
  EXPECT_EQ(again.skipped, 4);
  EXPECT_EQ(again.done, 4);
  EXPECT_EQ(results(), expected);
  expectUniqueConfigHashes(path("grid.db"));

  // A larger sweep over the same file runs only the new points.
  SweepSummary larger;
  ASSERT_EQ(runSweepCommand(options("grid.db", grid("4,5,6")), larger), 0);
  EXPECT_EQ(larger.total, 6);
  EXPECT_EQ(larger.executed, 2);
  EXPECT_EQ(larger.done, 6);
}

// A sweep streams its points: each resolved and hashed when it is claimed. It stores the configs
// and hashes the whole plan (planRuns) gives, with the same metrics bit for bit as running that
// plan's list, and runs a repeated config once (the total drops by the repeats).
TEST_F(SweepCommandTest, StreamedPointsStoreThePlansHashesAndMetrics) {
  const std::vector<std::string> args = grid("4,5,5");  // 6 points, 2 repeating earlier ones
  SweepSummary streamed;
  ASSERT_EQ(runSweepCommand(options("streamed.db", args), streamed), 0);
  EXPECT_EQ(streamed.total, 4);
  EXPECT_EQ(streamed.executed, 4);
  EXPECT_EQ(streamed.not_started, 0);

  const RunPlan plan = planRuns(kExperiment, args);
  EXPECT_EQ(plan.duplicates, 2);
  ASSERT_EQ(plan.runs.size(), 4u);
  std::map<std::string, std::string> planned;  // config hash -> stored config
  for (const PlannedRun& run : plan.runs) planned[run.config_hash] = storedConfigJson(run);
  std::map<std::string, std::string> stored;
  {
    ResultsDatabase r = ResultsDatabase::openReadOnly(path("streamed.db"));
    for (const auto& row : r.query("SELECT config_hash, config_json FROM runs").rows) stored[row[0].text] = row[1].text;
  }
  EXPECT_EQ(stored, planned);

  SweepSummary listed;
  {
    ResultsDatabase db = ResultsDatabase::open(path("listed.db"));
    ExperimentInfo info;
    info.name = plan.name;
    info.file_path = kExperiment;
    info.file_content = readExperimentText(kExperiment);
    const int64_t experiment = db.ensureExperiment(info);
    ASSERT_EQ(runPlannedSweep(options("", args), plan, db, experiment, listed), 0);
  }
  EXPECT_EQ(listed.executed, 4);
  const auto streamed_metrics = metricsByHash(path("streamed.db"));
  EXPECT_EQ(streamed_metrics.size(), 4u);
  EXPECT_EQ(streamed_metrics, metricsByHash(path("listed.db")));

  // Resumed: every point skipped by its stored hash, the repeats still found.
  SweepSummary again;
  ASSERT_EQ(runSweepCommand(options("streamed.db", args), again), 0);
  EXPECT_EQ(again.total, 4);
  EXPECT_EQ(again.executed, 0);
  EXPECT_EQ(again.skipped, 4);
}

// A fall is a result: the progress line names it, with its reason and time, instead of "done".
TEST(SweepProgressText, AFallSaysSo) {
  EXPECT_EQ(runOutcomeText(R"({"status": "done", "metrics": {"fell": 0, "fall_reason": ""}})"), "done");
  EXPECT_EQ(runOutcomeText(R"({"status": "done", "metrics": {"fell": 1, "fall_reason": "base_tilt", "fall_time_s": 2.24}})"),
            "fell (base_tilt at 2.24 s)");
  EXPECT_EQ(runOutcomeText("not json {"), "done");  // checkResult refuses it before; never a crash here
}

TEST_F(SweepCommandTest, DryRunPrintsThePointsAndCreatesNoFile) {
  SweepOptions o = options("dry.db", grid("4,5"));
  o.dry_run = true;
  testing::internal::CaptureStdout();
  const int code = runSweepCommand(o);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(code, 0);
  EXPECT_NE(out.find(": 4 runs (grid)"), std::string::npos) << out;
  EXPECT_NE(out.find("  every run: stabilizer.admittance.com_y=10"), std::string::npos) << out;  // the fixed words
  // The file's axis (com_x) comes first, the new one (kp) after it.
  for (const char* point : {"#0 stabilizer.admittance.com_x=0 stabilizer.dcm.kp=4", "#1 stabilizer.admittance.com_x=0 stabilizer.dcm.kp=5",
                            "#2 stabilizer.admittance.com_x=20 stabilizer.dcm.kp=4", "#3 stabilizer.admittance.com_x=20 stabilizer.dcm.kp=5"})
    EXPECT_NE(out.find(point), std::string::npos) << point << " missing from:\n" << out;
  EXPECT_FALSE(fs::exists(path("dry.db")));

  // More than 10 points: the first 10, then a count of the rest.
  o.args = grid("1,2,3,4,5,6");
  testing::internal::CaptureStdout();
  EXPECT_EQ(runSweepCommand(o), 0);
  const std::string many = testing::internal::GetCapturedStdout();
  EXPECT_NE(many.find(": 12 runs (grid)"), std::string::npos) << many;
  EXPECT_NE(many.find("... and 2 more"), std::string::npos) << many;
  EXPECT_NE(many.find("#9 stabilizer.admittance.com_x=20 stabilizer.dcm.kp=4"), std::string::npos) << many;
  EXPECT_EQ(many.find("#10 "), std::string::npos) << many;

  // Without --hashes the dry run only validates and counts: a repeated value is not looked for.
  o.args = grid("4,4.0");
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  EXPECT_EQ(runSweepCommand(o), 0);
  const std::string counted = testing::internal::GetCapturedStdout();
  EXPECT_NE(testing::internal::GetCapturedStderr().find("--hashes"), std::string::npos);
  EXPECT_NE(counted.find(": 4 runs (grid)"), std::string::npos) << counted;

  // A repeated value resolves to the same config: one run, not two (looked for with --hashes).
  o.dry_run_hashes = true;
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  EXPECT_EQ(runSweepCommand(o), 0);
  const std::string repeated = testing::internal::GetCapturedStdout();
  const std::string note = testing::internal::GetCapturedStderr();
  EXPECT_NE(repeated.find(": 2 runs (grid)"), std::string::npos) << repeated;
  EXPECT_NE(note.find("2 points repeat"), std::string::npos) << note;
}

// A sweep validates every point, then runs them: what the gait derives from the scene is printed
// once per distinct line, not once in each pass (before: twice each).
TEST_F(SweepCommandTest, SceneDerivationIsPrintedOnce) {
  const SweepOptions o = options("derived.db", {"stabilizer.dcm.kp=4,5", "scene.step_height_m=0.2", "simulation.duration_s=0.3"}, 1);
  testing::internal::CaptureStderr();
  const int code = runSweepCommand(o);
  const std::string err = testing::internal::GetCapturedStderr();
  ASSERT_EQ(code, 0) << err;
  std::map<std::string, int> lines;
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);)
    if (line.find("(derived from scene.step_height_m = 0.2") != std::string::npos) ++lines[line];
  EXPECT_EQ(lines.size(), 6u) << err;  // swing apex, CoM lift before and after, both setbacks, chest lean
  for (const auto& [line, count] : lines) EXPECT_EQ(count, 1) << line;
}

TEST_F(SweepCommandTest, BadInputExitsTwoAndLeavesTheDatabaseUntouched) {
  // A misspelt key: exit 2, one line naming it, no file.
  testing::internal::CaptureStderr();
  EXPECT_EQ(runSweepCommand(options("bad.db", {"stabilizer.dcm.kpp=1,2", kShortRun})), 2);
  const std::string message = testing::internal::GetCapturedStderr();
  EXPECT_NE(message.find("stabilizer.dcm.kpp"), std::string::npos) << message;
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
  EXPECT_FALSE(fs::exists(path("bad.db")));

  // A bad value in one point of an existing database: the file is byte for byte the same.
  { ResultsDatabase::open(path("existing.db")); }
  const std::string before = readText(path("existing.db"));
  const auto mtime = fs::last_write_time(path("existing.db"));
  testing::internal::CaptureStderr();
  EXPECT_EQ(runSweepCommand(options("existing.db", {"stabilizer.dcm.kp=4,abc", kShortRun})), 2);
  const std::string value_message = testing::internal::GetCapturedStderr();
  EXPECT_NE(value_message.find("stabilizer.dcm.kp"), std::string::npos) << value_message;
  EXPECT_EQ(readText(path("existing.db")), before);
  EXPECT_EQ(fs::last_write_time(path("existing.db")), mtime);
  EXPECT_FALSE(fs::exists(path("existing.db-wal")) && fs::file_size(path("existing.db-wal")) > 0);

  // A file that is not a results database: one line, exit 2, file unchanged.
  { std::ofstream(path("notes.db")) << "not a database\n"; }
  testing::internal::CaptureStderr();
  EXPECT_EQ(runSweepCommand(options("notes.db", grid("4"))), 2);
  const std::string db_message = testing::internal::GetCapturedStderr();
  EXPECT_EQ(std::count(db_message.begin(), db_message.end(), '\n'), 1) << db_message;
  EXPECT_NE(db_message.find("notes.db"), std::string::npos) << db_message;
  EXPECT_EQ(readText(path("notes.db")), "not a database\n");

  // No --db outside a dry run.
  EXPECT_EQ(runSweepCommand(options("", grid("4"))), 2);
}

TEST_F(SweepCommandTest, KillNineMidSweepThenResumeEqualsAnUninterruptedSweep) {
  const std::vector<std::string> args = grid("4,5,6");
  const pid_t pid = forkSweep(options("killed.db", args, 1), path("killed.log"));
  ASSERT_TRUE(waitForDone(path("killed.db"), 2)) << readText(path("killed.log"));
  kill(pid, SIGKILL);
  EXPECT_EQ(waitExitCode(pid), 1000 + SIGKILL);

  const std::map<std::string, int> after_kill = statuses(path("killed.db"));
  const int done_before = after_kill.count("done") ? after_kill.at("done") : 0;
  EXPECT_GE(done_before, 2);
  EXPECT_LT(done_before, 6);
  expectNoHalfWrittenRun(path("killed.db"));

  SweepSummary resumed;
  ASSERT_EQ(runSweepCommand(options("killed.db", args, 2), resumed), 0);
  EXPECT_EQ(resumed.total, 6);
  EXPECT_EQ(resumed.executed, 6 - done_before);
  EXPECT_EQ(statuses(path("killed.db")), (std::map<std::string, int>{{"done", 6}}));
  expectUniqueConfigHashes(path("killed.db"));
  expectNoHalfWrittenRun(path("killed.db"));

  ASSERT_EQ(runSweepCommand(options("straight.db", args, 2)), 0);
  const auto killed = metricsByHash(path("killed.db"));
  const auto straight = metricsByHash(path("straight.db"));
  EXPECT_EQ(killed.size(), 6u);
  EXPECT_EQ(killed, straight);
}

TEST_F(SweepCommandTest, TwoSweepsWriteOneDatabaseAtOnce) {
  const pid_t a = forkSweep(options("shared.db", grid("4,5"), 1), path("a.log"));
  const pid_t b = forkSweep(options("shared.db", grid("6,7"), 1), path("b.log"));
  EXPECT_EQ(waitExitCode(a), 0) << readText(path("a.log"));
  EXPECT_EQ(waitExitCode(b), 0) << readText(path("b.log"));
  for (const char* log : {"a.log", "b.log"}) EXPECT_EQ(readText(path(log)).find("locked"), std::string::npos) << readText(path(log));
  EXPECT_EQ(statuses(path("shared.db")), (std::map<std::string, int>{{"done", 8}}));
  ResultsDatabase r = ResultsDatabase::openReadOnly(path("shared.db"));
  EXPECT_EQ(r.query("SELECT count(*) FROM experiments").rows.at(0).at(0).text, "1");
  EXPECT_EQ(r.query("SELECT count(DISTINCT kp) FROM results").rows.at(0).at(0).text, "4");
  expectUniqueConfigHashes(path("shared.db"));
}

TEST_F(SweepCommandTest, SigintStopsMarksRunningInterruptedAndResumeCompletes) {
  // 4 s of simulation (~1 s a run) so the signal lands while a run is in flight.
  const std::vector<std::string> args = grid("4,5", "simulation.duration_s=4.0");
  const pid_t pid = forkSweep(options("sigint.db", args, 1), path("sigint.log"));
  ASSERT_TRUE(waitForDone(path("sigint.db"), 1, true)) << readText(path("sigint.log"));
  kill(pid, SIGINT);
  EXPECT_EQ(waitExitCode(pid), 130) << readText(path("sigint.log"));
  EXPECT_NE(readText(path("sigint.log")).find("interrupted"), std::string::npos) << readText(path("sigint.log"));

  const std::map<std::string, int> stopped = statuses(path("sigint.db"));
  const int done_before = stopped.count("done") ? stopped.at("done") : 0;
  EXPECT_GE(done_before, 1);
  EXPECT_LT(done_before, 4);
  // The run in flight is marked interrupted; on a loaded machine the test may be descheduled long
  // enough for that run to finish before the signal arrives, leaving none in flight.
  const int interrupted = stopped.count("interrupted") ? stopped.at("interrupted") : 0;
  EXPECT_LE(interrupted, 1);
  EXPECT_LE(done_before + interrupted, 4);
  EXPECT_EQ(stopped.count("running"), 0u);
  expectNoHalfWrittenRun(path("sigint.db"));

  SweepSummary resumed;
  ASSERT_EQ(runSweepCommand(options("sigint.db", args, 2), resumed), 0);
  EXPECT_EQ(resumed.executed, 4 - done_before);
  EXPECT_EQ(statuses(path("sigint.db")), (std::map<std::string, int>{{"done", 4}}));
  expectUniqueConfigHashes(path("sigint.db"));
}

TEST_F(SweepCommandTest, FailedRunsAreRecordedSkippedAndRetried) {
  // A stand-in binary: kp = 5 exits 3 with a message, kp = 6 prints no JSON; others run for real.
  const std::string fake = path("fake-stairlab.sh");
  {
    std::ofstream script(fake);
    // The point's config arrives on stdin (`run --resolved -`).
    script << "#!/bin/sh\n"
           << "input=$(cat)\n"
           << "case \"$input\" in\n"
           << "  *'stabilizer.dcm.kp\\\": 5,'*) echo 'first line' >&2; echo 'stairlab: boom at kp 5' >&2; exit 3 ;;\n"
           << "  *'stabilizer.dcm.kp\\\": 6,'*) echo 'not json'; exit 0 ;;\n"
           << "esac\n"
           << "printf '%s' \"$input\" | exec '" << stairlabBinary() << "' \"$@\"\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  SweepOptions o = options("fail.db", grid("4,5,6"));
  o.executable = fake;

  SweepSummary first;
  testing::internal::CaptureStderr();
  EXPECT_EQ(runSweepCommand(o, first), 1);
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("4 runs failed"), std::string::npos) << log;
  EXPECT_EQ(first.done, 2);
  EXPECT_EQ(first.failed, 4);
  {
    ResultsDatabase r = ResultsDatabase::openReadOnly(path("fail.db"));
    std::multiset<std::string> errors;
    for (const auto& row : r.query("SELECT error FROM runs WHERE status = 'error'").rows) errors.insert(row[0].text);
    ASSERT_EQ(errors.size(), 4u);
    EXPECT_EQ(errors.count("stairlab: boom at kp 5"), 2u);
    for (const std::string& e : errors)
      if (e != "stairlab: boom at kp 5") {
        EXPECT_NE(e.find("unparsable output"), std::string::npos) << e;
      }
  }
  expectNoHalfWrittenRun(path("fail.db"));

  // Without --retry-failed the errors stay errors, and nothing runs.
  SweepSummary again;
  testing::internal::CaptureStderr();
  EXPECT_EQ(runSweepCommand(o, again), 1);
  testing::internal::GetCapturedStderr();
  EXPECT_EQ(again.executed, 0);
  EXPECT_EQ(again.failed, 4);

  // --retry-failed with the real binary completes them.
  SweepOptions retry = options("fail.db", grid("4,5,6"));
  retry.retry_failed = true;
  SweepSummary retried;
  EXPECT_EQ(runSweepCommand(retry, retried), 0);
  EXPECT_EQ(retried.executed, 4);
  EXPECT_EQ(statuses(path("fail.db")), (std::map<std::string, int>{{"done", 6}}));

  // --fail-fast with one job: the first point (kp = 5 here) fails, nothing else starts.
  SweepOptions fast = options("fast.db", grid("5,4"), 1);
  fast.executable = fake;
  fast.fail_fast = true;
  SweepSummary stopped;
  testing::internal::CaptureStderr();
  EXPECT_EQ(runSweepCommand(fast, stopped), 1);
  testing::internal::GetCapturedStderr();
  EXPECT_EQ(stopped.failed, 1);
  EXPECT_EQ(stopped.executed, 0);
  EXPECT_EQ(stopped.not_started, 3);
  EXPECT_EQ(statuses(path("fast.db")), (std::map<std::string, int>{{"error", 1}}));
}

// The experiment file edited while the sweep runs: every stored config (config_json and the
// parameters the child printed) is the one planned before the edit, i.e. what ran.
TEST_F(SweepCommandTest, MidSweepEditOfTheExperimentFileChangesNothingStored) {
  const std::string experiment = path("edited.yaml");
  const std::string original = readText(kExperiment);
  ASSERT_NE(original.find("swing_height_m: 0.24"), std::string::npos);
  { std::ofstream(experiment) << original; }
  SweepOptions o = options("edit.db", grid("4,5,6"), 1);
  o.experiment_path = experiment;
  const pid_t pid = forkSweep(o, path("edit.log"));
  ASSERT_TRUE(waitForDone(path("edit.db"), 1)) << readText(path("edit.log"));
  std::string edited = original;
  edited.replace(edited.find("swing_height_m: 0.24"), 20, "swing_height_m: 0.21");
  { std::ofstream(experiment) << edited; }
  EXPECT_EQ(waitExitCode(pid), 0) << readText(path("edit.log"));

  ResultsDatabase r = ResultsDatabase::openReadOnly(path("edit.db"));
  const auto rows = r.query(
      "SELECT runs.id, runs.config_json, parameters.value_text FROM runs JOIN parameters ON parameters.run_id = runs.id"
      " WHERE parameters.key = 'gait.swing_height_m' AND runs.status = 'done'");
  ASSERT_EQ(rows.rows.size(), 6u);
  for (const auto& row : rows.rows) {
    EXPECT_NE(row[1].text.find("\"gait.swing_height_m\": 0.24"), std::string::npos) << "run " << row[0].text;
    EXPECT_EQ(row[2].text, "0.24") << "run " << row[0].text << " ran another config than the one stored";
  }
  // Every parameter the child printed equals the stored config's value (paths stored relative).
  const std::string value = "replace(p.value_text, '" + std::string(STAIRLAB_SOURCE_DIR) + "/', '')";
  const auto mismatches = r.query(
      "SELECT p.run_id, p.key, p.value_text FROM parameters p JOIN runs ON runs.id = p.run_id WHERE instr(runs.config_json,"
      " '\"' || p.key || '\": ' || " + value + ") = 0 AND instr(runs.config_json, '\"' || p.key || '\": \"' || " + value +
      " || '\"') = 0");
  EXPECT_TRUE(mismatches.rows.empty()) << mismatches.rows.size() << " mismatches, first " << mismatches.rows.at(0).at(1).text;
  // A resume with the edited file is another experiment file: its runs are new, the old ones stay.
  SweepSummary resumed;
  o.experiment_path = experiment;
  ASSERT_EQ(runSweepCommand(o, resumed), 0);
  EXPECT_EQ(resumed.executed, 6);
}

// A resolved config whose model file changed after planning is refused, never run on the new file.
TEST_F(SweepCommandTest, ResolvedConfigRefusesAChangedModelFile) {
  const std::string urdf = path("robot.urdf");
  fs::copy_file(std::string(STAIRLAB_SOURCE_DIR) + "/assets/hrp4/hrp4.urdf", urdf);
  const ExperimentConfig config = loadExperiment(kExperiment, {"robot.urdf=" + urdf, kShortRun});
  const auto planned_hashes = modelFileHashes(config);
  const std::string document = resolvedConfigDocument(config, planned_hashes);
  const ExperimentConfig back = loadResolvedConfig(document, "doc.json");
  EXPECT_EQ(resolvedConfigJson(back), resolvedConfigJson(config));
  EXPECT_EQ(back.name, config.name);
  { std::ofstream(urdf, std::ios::app) << "<!-- edited -->\n"; }
  try {
    loadResolvedConfig(document, "doc.json");
    ADD_FAILURE() << "a changed URDF was accepted";
  } catch (const YamlConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("doc.json: key 'robot.urdf': the file changed since the run was planned", 0), 0u)
        << e.what();
  }
  // The run hash covers the model: the edited URDF is another run of the same config.
  const ExperimentConfig edited = loadExperiment(kExperiment, {"robot.urdf=" + urdf, kShortRun});
  EXPECT_NE(ResultsDatabase::runHash(resolvedConfigJson(edited), modelFileHashes(edited)),
            ResultsDatabase::runHash(resolvedConfigJson(config), planned_hashes));
}

// A resume under another URDF runs every point again under new hashes, and `runs` shows the split.
TEST_F(SweepCommandTest, ResumeWithAnotherUrdfIsVisibleAndNeverMixed) {
  const std::string urdf = path("robot.urdf");
  fs::copy_file(std::string(STAIRLAB_SOURCE_DIR) + "/assets/hrp4/hrp4.urdf", urdf);
  std::vector<std::string> args = grid("4");
  args.push_back("robot.urdf=" + urdf);
  SweepSummary first, second;
  ASSERT_EQ(runSweepCommand(options("urdf.db", args), first), 0);
  { std::ofstream(urdf, std::ios::app) << "<!-- edited -->\n"; }
  ASSERT_EQ(runSweepCommand(options("urdf.db", args), second), 0);
  EXPECT_EQ(second.executed, 2);
  EXPECT_EQ(second.skipped, 0);
  testing::internal::CaptureStdout();
  EXPECT_EQ(runRunsCommand(path("urdf.db")), 0);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("provenance differs across runs (2 groups)"), std::string::npos) << out;
}

TEST_F(SweepCommandTest, RunPastItsTimeoutIsStoredAsATimeout) {
  SweepOptions o = options("timeout.db", grid("4", "simulation.duration_s=8.0"));
  o.run_timeout_s = 0.3;
  SweepSummary s;
  testing::internal::CaptureStderr();
  EXPECT_EQ(runSweepCommand(o, s), 1);
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_EQ(s.failed, 2);
  EXPECT_EQ(s.timed_out, 2);
  EXPECT_NE(log.find("2 timed out"), std::string::npos) << log;
  ResultsDatabase r = ResultsDatabase::openReadOnly(path("timeout.db"));
  for (const auto& row : r.query("SELECT status, error FROM results").rows) {
    EXPECT_EQ(row[0].text, "error");
    EXPECT_EQ(row[1].text, "timeout: no result within 0.3 s (--run-timeout)");
  }
  o.run_timeout_s = -1;
  testing::internal::CaptureStderr();
  EXPECT_EQ(runSweepCommand(o), 2);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("--run-timeout"), std::string::npos);
}

// Two sweeps of the same points at once: each run once, and both wait for the other's runs and
// exit 0.
TEST_F(SweepCommandTest, TwoSweepsOfTheSameFileBothExitZero) {
  const pid_t a = forkSweep(options("same.db", grid("4,5"), 1), path("a.log"));
  const pid_t b = forkSweep(options("same.db", grid("4,5"), 1), path("b.log"));
  EXPECT_EQ(waitExitCode(a), 0) << readText(path("a.log"));
  EXPECT_EQ(waitExitCode(b), 0) << readText(path("b.log"));
  EXPECT_EQ(statuses(path("same.db")), (std::map<std::string, int>{{"done", 4}}));
  expectUniqueConfigHashes(path("same.db"));
  expectNoHalfWrittenRun(path("same.db"));
  ResultsDatabase r = ResultsDatabase::openReadOnly(path("same.db"));
  // Each run was claimed once: the two sweeps' pids split the four runs between them.
  EXPECT_EQ(r.query("SELECT COUNT(DISTINCT pid) <= 2 AND COUNT(*) = 4 FROM runs").rows.at(0).at(0).text, "1");
}

// The disk fills mid-sweep: exit 3 "storage failed", no row left running.
TEST_F(SweepCommandTest, DiskFullMidSweepExitsThreeWithNoRunningRow) {
  const std::string mount_point = path("small");
  fs::create_directories(mount_point);
  if (::mount("tmpfs", mount_point.c_str(), "tmpfs", 0, "size=2m") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << ")";
  struct Unmount {
    std::string dir;
    ~Unmount() { ::umount2(dir.c_str(), MNT_DETACH); }
  } unmount{mount_point};
  // Two jobs: whichever write fails first (a run's result or the next claim), another run is in
  // flight and must end interrupted.
  SweepOptions o = options("", grid("4,5,6,7"), 2);
  o.db_path = mount_point + "/full.db";
  const pid_t pid = forkSweep(o, path("full.log"));
  ASSERT_TRUE(waitForDone(o.db_path, 1)) << readText(path("full.log"));
  {
    std::FILE* filler = std::fopen((mount_point + "/filler").c_str(), "wb");
    ASSERT_NE(filler, nullptr);
    std::setvbuf(filler, nullptr, _IONBF, 0);
    const std::string block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), filler) == block.size()) {
    }
    std::fclose(filler);
  }
  const int code = waitExitCode(pid);
  const std::string log = readText(path("full.log"));
  EXPECT_EQ(code, 3) << log;
  EXPECT_NE(log.find("stairlab: storage failed: "), std::string::npos) << log;
  EXPECT_NE(log.find("the runs in flight are marked interrupted"), std::string::npos) << log;
  fs::remove(mount_point + "/filler");
  const std::map<std::string, int> after = statuses(o.db_path);
  EXPECT_EQ(after.count("running"), 0u) << log;
  EXPECT_GE(after.count("interrupted") ? after.at("interrupted") : 0, 1) << log;
  EXPECT_FALSE(fs::exists(o.db_path + "-reserve"));
  // With room again, a resume completes the sweep.
  SweepSummary resumed;
  EXPECT_EQ(runSweepCommand(o, resumed), 0);
  EXPECT_EQ(statuses(o.db_path), (std::map<std::string, int>{{"done", 8}}));
}

// The default run timeout: 20 x the simulated time + 60 s, the simulated time being the set
// duration or a bound of the plan's duration + 2 s.
TEST(RunPlan, DefaultTimeoutIsTwentyTimesTheSimulatedTimePlusAMinute) {
  const RunPlan short_plan = planRuns(kExperiment, {kShortRun});
  ASSERT_EQ(short_plan.runs.size(), 2u);
  EXPECT_EQ(defaultRunTimeout(short_plan.runs[0]), 20.0 * 0.5 + 60.0);
  const RunPlan full = planRuns(kExperiment, {});
  ClosedLoopSetup setup = closedLoopSetup(loadExperiment(kExperiment));
  setup.duration_s = 0.01;
  const double plan_duration_s = runClosedLoop(setup).plan_duration_s;
  EXPECT_GE(full.runs[0].simulated_s, plan_duration_s + 2.0);
  EXPECT_LE(full.runs[0].simulated_s, 3.0 * (plan_duration_s + 2.0));  // a bound, not a guess
  // The document the child gets loads back to the stored config (root stripped for storage).
  const ExperimentConfig back = loadResolvedConfig(runDocument(full.name, full.runs[0]), "plan");
  EXPECT_EQ(resolvedConfigJson(back), full.runs[0].config_json);
  EXPECT_EQ(storedConfigJson(full.runs[0]).find(STAIRLAB_SOURCE_DIR), std::string::npos);
}

// Measured, not judged: 8 runs of ~1 s (5 s simulated) with one and with two jobs.
TEST_F(SweepCommandTest, ThroughputOfTwoJobsAgainstOne) {
  const std::vector<std::string> args = grid("4,5,6,7", "simulation.duration_s=5.0");
  // CPU seconds of the reaped children: CPU / wall is the parallelism the machine actually gave.
  auto childCpu = [] {
    rusage usage{};
    getrusage(RUSAGE_CHILDREN, &usage);
    return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  };
  SweepSummary one, two;
  const double cpu0 = childCpu();
  ASSERT_EQ(runSweepCommand(options("one.db", args, 1), one), 0);
  const double cpu1 = childCpu();
  ASSERT_EQ(runSweepCommand(options("two.db", args, 2), two), 0);
  const double cpu2 = childCpu();
  EXPECT_EQ(one.executed, 8);
  EXPECT_EQ(two.executed, 8);
  std::printf("[ measured ] 8 runs: --jobs 1 %.2f s, --jobs 2 %.2f s, throughput ratio %.2f (goal >= 1.8 on 2 free cores)\n",
              one.wall_s, two.wall_s, one.wall_s / two.wall_s);
  std::printf("[ measured ] children CPU / wall: --jobs 1 %.2f, --jobs 2 %.2f (CPU per run %.2f s)\n", (cpu1 - cpu0) / one.wall_s,
              (cpu2 - cpu1) / two.wall_s, (cpu2 - cpu0) / 16.0);
  std::printf("[ measured ] database share of wall time: --jobs 1 %.3f s (%.2f%%), --jobs 2 %.3f s (%.2f%%)\n",
              one.database_s, 100.0 * one.database_s / one.wall_s, two.database_s, 100.0 * two.database_s / two.wall_s);
}

}  // namespace
}  // namespace stairlab
