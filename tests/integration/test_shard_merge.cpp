// Shards and their merge on real SQLite files: the deterministic slicing of a sweep's points
// (`sweep --shard`), `stairlab merge` (one row per config hash, experiments not duplicated, a
// second merge changes nothing, differing metrics reported, running runs left for a later merge,
// a failed run replaced by its later success, tunings merged under new ids with their evaluations,
// every schema table merged, bad shards refused before anything is written, shards and foreign
// files never written, a failed merge leaving no new file) and the scripts `stairlab slurm`
// writes. The real Slurm run is tests/slurm/run.sh.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/mount.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "runner/cluster/SlurmCommand.h"
#include "runner/report/ReportCommand.h"
#include "runner/store/MergeCommand.h"
#include "runner/store/NewDatabaseFile.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/config/ClosedLoopMetrics.h"
#include "runner/store/ShardMerge.h"
#include "runner/sweep/RunPlan.h"
#include "runner/sweep/Shard.h"
#include "runner/sweep/SweepCommand.h"
#include "runner/tune/TuneCommand.h"
#include "runner/store/TuningStore.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

const std::string kExperiment = std::string(STAIRLAB_SOURCE_DIR) + "/experiments/ci-sanity.yaml";

class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/stairlab-shard-XXXXXX";
    path_ = ::mkdtemp(pattern);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A run's `stairlab run --json` result with the metrics given (the rest of a real result's
// fields are not needed by the database).
std::string resultJson(double kp, double dcm_error_rms_m, double wall_time_s, const std::string& fall_reason = "") {
  std::ostringstream j;
  j.precision(17);
  j << "{\"status\": \"done\", \"params\": {\"stabilizer.dcm.kp\": \"" << kp << "\", \"scene.step_height_m\": \"0.12\"},"
    << " \"metrics\": {\"dcm_error_rms_m\": " << dcm_error_rms_m << ", \"fell\": 0, \"fall_reason\": \"" << fall_reason
    << "\", \"wall_time_s\": " << wall_time_s << "}}";
  return j.str();
}

ExperimentInfo experiment() { return {"shard-test", "experiments/shard-test.yaml", "name: shard-test\n", ""}; }

// One done run of config `hash` in the database at `path`.
void addDoneRun(const std::string& path, const std::string& hash, double kp, double error, double wall_time_s = 1.0) {
  ResultsDatabase db = ResultsDatabase::open(path);
  const int64_t e = db.ensureExperiment(experiment());
  const RunClaim claim = db.claimRun(e, hash, "{\"stabilizer.dcm.kp\": " + std::to_string(kp) + "}", 0, true);
  ASSERT_EQ(claim.action, RunClaim::Action::kRun);
  db.finishRun(claim.run_id, resultJson(kp, error, wall_time_s));
}

// Every table of the schema (those the file has), the results view and the schema SQL, as text:
// what "changes nothing" compares.
std::string dump(const std::string& path) {
  ResultsDatabase db = ResultsDatabase::openReadOnly(path);
  std::string text;
  std::vector<std::string> queries = {"SELECT * FROM results ORDER BY run_id", "SELECT sql FROM sqlite_master ORDER BY name"};
  for (const SchemaTable& table : ResultsDatabase::schemaTables())
    if (!db.query("SELECT 1 FROM sqlite_master WHERE name = '" + table.name + "'").rows.empty())
      queries.push_back("SELECT * FROM " + table.name + " ORDER BY 1, 2");
  for (const std::string& sql : queries)
    for (const auto& row : db.query(sql).rows) {
      for (const QueryCell& cell : row) text += cell.text + "|";
      text += "\n";
    }
  return text;
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// Every tuning with its evaluations, one line each, without the ids (a merge renumbers them),
// sorted: what a merged database must hold of its shards' tunings, all of it.
std::vector<std::string> tuningRows(const std::string& path) {
  ResultsDatabase db = ResultsDatabase::openReadOnly(path);
  std::vector<std::string> rows;
  for (const auto& row :
       db.query("SELECT t.spec_hash, t.experiment, t.algorithm, t.objective, t.variables_json, t.status, t.best_evaluation,"
                " e.idx, e.params_json, quote(e.objective), e.falls, e.runs FROM tunings t LEFT JOIN tune_evaluations e"
                " ON e.tuning_id = t.id").rows) {
    std::string line;
    for (const QueryCell& cell : row) line += cell.text + "|";
    rows.push_back(line);
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

template <class T>
std::vector<T> joinedSorted(std::vector<T> a, const std::vector<T>& b) {
  a.insert(a.end(), b.begin(), b.end());
  std::sort(a.begin(), a.end());
  return a;
}

// One tuning of spec hash `hash` in the database at `path`: its evaluations' objectives in order
// (their point {"k": i}), the status it ends with (done: best = the lowest).
void addTuning(const std::string& path, const std::string& hash, const std::vector<double>& objectives,
               const std::string& status = "done") {
  ResultsDatabase db = ResultsDatabase::open(path);
  TuningStore store(db);
  const int64_t id = store.ensureTuning({"shard-test", hash, "LN_SBPLX", "mean dcm_error_rms_m", "[]"});
  int best = -1;
  for (size_t i = 0; i < objectives.size(); ++i) {
    store.recordEvaluation(id, static_cast<int>(i), "{\"k\": " + std::to_string(i) + "}", objectives[i], 0, 1);
    if (best < 0 || objectives[i] < objectives[best]) best = static_cast<int>(i);
  }
  if (status != "running") store.finish(id, status, best, static_cast<int>(objectives.size()));
}

// The journal mode a database file's header records, read without SQLite (byte 18: 1 rollback
// journal, 2 WAL).
int journalModeByte(const std::string& path) { return static_cast<unsigned char>(readBytes(path).at(18)); }

// Runs `f` with stderr captured; returns what it wrote.
template <class F>
std::string stderrOf(F&& f, int& code) {
  testing::internal::CaptureStderr();
  code = f();
  return testing::internal::GetCapturedStderr();
}

std::string one(const std::string& path, const std::string& sql) {
  ResultsDatabase db = ResultsDatabase::openReadOnly(path);
  const QueryResult r = db.query(sql);
  return r.rows.empty() ? "" : r.rows[0][0].text;
}

TEST(Shard, ParsesIndexOverCount) {
  const Shard s = parseShard("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  EXPECT_TRUE(s.contains(7));
  EXPECT_FALSE(s.contains(8));
  EXPECT_FALSE(parseShard("0/1").active());
}

TEST(Shard, RefusesBadTextNamingTheCommandLine) {
  for (const char* text : {"5/5", "1/0", "-1/3", "a/3", "3", "1/2/3", ""}) {
    try {
      parseShard(text);
      ADD_FAILURE() << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("command line: --shard '" + std::string(text) + "': ", 0), 0u) << e.what();
    }
  }
}

TEST(Shard, SlurmTakesTheArrayTaskRelativeToItsMinimum) {
  const std::map<std::string, std::string> env = {
      {"SLURM_ARRAY_TASK_ID", "12"}, {"SLURM_ARRAY_TASK_MIN", "10"}, {"SLURM_ARRAY_TASK_COUNT", "4"}};
  const auto lookup = [&](const char* name) -> const char* {
    const auto found = env.find(name);
    return found == env.end() ? nullptr : found->second.c_str();
  };
  const Shard s = parseShard("slurm", lookup);
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 4);
  try {
    parseShard("slurm", [](const char*) -> const char* { return nullptr; });
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SLURM_ARRAY_TASK_COUNT is not set"), std::string::npos) << e.what();
  }
}

// The shards of one sweep partition its runs: disjoint, complete, the same hashes as the whole.
TEST(Shard, ShardsPartitionTheSweepsRunsWithTheSameHashes) {
  const std::vector<std::string> args = {"stabilizer.dcm.kp=3,4,5,6,7"};
  const RunPlan whole = planRuns(kExperiment, args, PlanDetail::kHashes);
  ASSERT_EQ(whole.runs.size(), 2u * 5u * 2u);
  std::map<std::string, int> seen;
  for (int i = 0; i < 3; ++i) {
    const RunPlan part = planRuns(kExperiment, args, PlanDetail::kHashes, Shard{i, 3});
    EXPECT_EQ(part.points, static_cast<int>(whole.runs.size()));
    for (const PlannedRun& run : part.runs) {
      const int index = std::stoi(run.description.substr(1));
      EXPECT_EQ(index % 3, i) << run.description;
      ++seen[run.config_hash];
    }
  }
  ASSERT_EQ(seen.size(), whole.runs.size());
  for (const PlannedRun& run : whole.runs) EXPECT_EQ(seen[run.config_hash], 1) << run.description;
}

// The stairlab binary beside this test executable (or $STAIRLAB_BINARY), run by the sweeps.
std::string stairlabBinary() {
  if (const char* env = std::getenv("STAIRLAB_BINARY"); env && *env) return env;
  return (fs::read_symlink("/proc/self/exe").parent_path() / "stairlab").string();
}

std::string doneMetrics(const std::string& path) {
  std::string compared;
  for (const std::string& name : timingMetrics()) compared += (compared.empty() ? "'" : ", '") + name + "'";
  ResultsDatabase db = ResultsDatabase::openReadOnly(path);
  std::string text;
  for (const auto& row : db.query("SELECT r.config_hash, r.config_json, m.name, quote(m.value_real), quote(m.value_text)"
                                  " FROM runs r JOIN metrics m ON m.run_id = r.id WHERE r.status = 'done' AND m.name"
                                  " NOT IN (" + compared + ") ORDER BY 1, 3").rows) {
    for (const QueryCell& cell : row) text += cell.text + "|";
    text += "\n";
  }
  return text;
}

// Two shards of real closed-loop runs, merged, equal the unsharded sweep run by run. One shard
// finds a run left `running` by another node (a dead earlier attempt of its task) and runs it.
TEST(ShardSweep, MergedShardsEqualTheWholeSweep) {
  ASSERT_TRUE(fs::exists(stairlabBinary())) << stairlabBinary() << " missing: build the stairlab target first";
  TempDir dir;
  SweepOptions o;
  o.experiment_path = kExperiment;
  o.args = {"scene.step_height_m=0.12", "stabilizer.dcm.ki=20", "stabilizer.dcm.kp=4,5,6", "simulation.duration_s=2"};
  o.jobs = 2;
  o.executable = stairlabBinary();
  o.db_path = dir.file("whole.db");
  ASSERT_EQ(runSweepCommand(o), 0);

  const RunPlan second = planRuns(kExperiment, o.args, PlanDetail::kHashes, Shard{1, 2});
  ASSERT_EQ(second.runs.size(), 1u);
  {
    ResultsDatabase shard = ResultsDatabase::open(dir.file("shard-1.db"));
    const int64_t e = shard.ensureExperiment({"ci-sanity", kExperiment, readText(kExperiment), ""});
    shard.claimRun(e, second.runs[0].config_hash, "{}", 0, false);
    shard.query("UPDATE runs SET host = 'node-7', pid = 1");
  }
  SweepSummary summary;
  for (int i = 0; i < 2; ++i) {
    SweepOptions part = o;
    part.shard = std::to_string(i) + "/2";
    part.db_path = dir.file("shard-" + std::to_string(i) + ".db");
    EXPECT_EQ(runSweepCommand(part, summary), 0) << part.shard;
    EXPECT_EQ(summary.total, i == 0 ? 2 : 1);
    EXPECT_EQ(summary.executed, summary.total);
  }
  EXPECT_EQ(runMergeCommand({dir.file("merged.db"), {dir.file("shard-0.db"), dir.file("shard-1.db")}}), 0);
  const std::string whole = doneMetrics(dir.file("whole.db"));
  EXPECT_EQ(std::count(whole.begin(), whole.end(), '\n') % 3, 0);
  EXPECT_GT(whole.size(), 3u * 20u * 10u);
  EXPECT_EQ(doneMetrics(dir.file("merged.db")), whole);
}

// An unsharded sweep on a database another host holds a run of (a shared file system) cannot
// tell whether that sweep lives: it waits, says once which host holds what and how to reclaim;
// with --reclaim-other-hosts it runs that point again and completes. 2 s runs, 2 points.
TEST(ShardSweep, OtherHostsRunningRowsAreExplainedAndReclaimedOnRequest) {
  TempDir dir;
  const std::vector<std::string> args = {"scene.step_height_m=0.12", "stabilizer.dcm.ki=20", "stabilizer.dcm.kp=4,5",
                                         "simulation.duration_s=2"};
  const RunPlan plan = planRuns(kExperiment, args, PlanDetail::kHashes, Shard{});
  ASSERT_EQ(plan.runs.size(), 2u);
  const std::string db = dir.file("shared.db");
  {
    ResultsDatabase d = ResultsDatabase::open(db);
    const int64_t e = d.ensureExperiment({"ci-sanity", kExperiment, readText(kExperiment), ""});
    d.claimRun(e, plan.runs[1].config_hash, "{}", 0, false);
    d.query("UPDATE runs SET host = 'node-7', pid = 1");
  }
  std::string words;
  for (const std::string& a : args) words += " " + a;
  const std::string log = dir.file("wait.log");
  const std::string waiting = "timeout 8 " + stairlabBinary() + " sweep " + kExperiment + words + " --db " + db +
                              " --jobs 1 2> " + log;
  EXPECT_NE(std::system(waiting.c_str()), 0);  // stopped by the timeout, still waiting
  EXPECT_NE(readText(log).find("waiting for runs another host holds as running: node-7 (1); if that sweep is gone, "
                               "rerun with --reclaim-other-hosts"),
            std::string::npos)
      << readText(log);

  SweepOptions o;
  o.experiment_path = kExperiment;
  o.args = args;
  o.jobs = 1;
  o.executable = stairlabBinary();
  o.db_path = db;
  o.reclaim_other_hosts = true;
  SweepSummary summary;
  ASSERT_EQ(runSweepCommand(o, summary), 0);
  EXPECT_EQ(summary.done, 2);
  EXPECT_EQ(summary.executed, 1);  // the point held by node-7; the other was done while waiting
  ResultsDatabase d = ResultsDatabase::open(db);
  EXPECT_EQ(d.query("SELECT COUNT(*) FROM runs WHERE status = 'done'").rows[0][0].text, "2");
}

TEST(ShardMerge, MergesRunsOnceAndExperimentsOnce) {
  TempDir dir;
  addDoneRun(dir.file("a.db"), "h1", 3, 0.011);
  addDoneRun(dir.file("a.db"), "h2", 4, 0.012);
  addDoneRun(dir.file("b.db"), "h3", 5, 0.013);
  ResultsDatabase out = ResultsDatabase::open(dir.file("out.db"));
  const ShardMergeResult a = mergeShard(out, dir.file("a.db"));
  EXPECT_EQ(a.experiments_added, 1);
  EXPECT_EQ(a.added, 2);
  const ShardMergeResult b = mergeShard(out, dir.file("b.db"));
  EXPECT_EQ(b.experiments_added, 0);
  EXPECT_EQ(b.added, 1);
  EXPECT_EQ(one(dir.file("out.db"), "SELECT COUNT(*) FROM experiments"), "1");
  EXPECT_EQ(one(dir.file("out.db"), "SELECT COUNT(*) FROM runs WHERE status = 'done'"), "3");
  // Typed results view, parameters and metrics as the shard stored them, the provenance kept.
  EXPECT_EQ(one(dir.file("out.db"), "SELECT dcm_error_rms_m FROM results WHERE kp = 5"), "0.013");
  EXPECT_EQ(one(dir.file("out.db"), "SELECT pid FROM runs WHERE config_hash = 'h3'"), std::to_string(::getpid()));
  EXPECT_EQ(one(dir.file("out.db"), "SELECT COUNT(*) FROM metrics"), "12");
}

TEST(ShardMerge, MergingTwiceChangesNothing) {
  TempDir dir;
  addDoneRun(dir.file("a.db"), "h1", 3, 0.011);
  addDoneRun(dir.file("b.db"), "h2", 4, 0.012);
  EXPECT_EQ(runMergeCommand({dir.file("out.db"), {dir.file("a.db"), dir.file("b.db")}}), 0);
  const std::string before = dump(dir.file("out.db"));
  EXPECT_EQ(runMergeCommand({dir.file("out.db"), {dir.file("a.db"), dir.file("b.db")}}), 0);
  EXPECT_EQ(dump(dir.file("out.db")), before);
  ResultsDatabase out = ResultsDatabase::open(dir.file("out.db"));
  const ShardMergeResult again = mergeShard(out, dir.file("a.db"));
  EXPECT_EQ(again.added + again.updated, 0);
  EXPECT_EQ(again.unchanged, 1);
}

// The same config hash done in two shards with other metrics: reported, the first kept. The
// wall-time metrics differ between any two executions and do not count.
TEST(ShardMerge, DifferingMetricsForOneHashAreReported) {
  TempDir dir;
  addDoneRun(dir.file("a.db"), "h1", 3, 0.011, 1.0);
  addDoneRun(dir.file("b.db"), "h1", 3, 0.011, 2.5);
  addDoneRun(dir.file("c.db"), "h1", 3, 0.019, 1.0);
  ResultsDatabase out = ResultsDatabase::open(dir.file("out.db"));
  mergeShard(out, dir.file("a.db"));
  const ShardMergeResult b = mergeShard(out, dir.file("b.db"));
  EXPECT_TRUE(b.conflicts.empty());
  EXPECT_EQ(b.unchanged, 1);
  const ShardMergeResult c = mergeShard(out, dir.file("c.db"));
  ASSERT_EQ(c.conflicts.size(), 1u);
  EXPECT_EQ(c.conflicts[0].config_hash, "h1");
  EXPECT_EQ(c.conflicts[0].experiment, "shard-test");
  EXPECT_EQ(c.conflicts[0].differences, "dcm_error_rms_m 0.011 vs 0.019");
  EXPECT_EQ(one(dir.file("out.db"), "SELECT dcm_error_rms_m FROM results"), "0.011");
  EXPECT_EQ(runMergeCommand({dir.file("out.db"), {dir.file("c.db")}}), 1);
}

TEST(ShardMerge, WallTimeMetricsAreTheClosedLoopTimings) {
  const std::vector<std::string> names = timingMetrics();
  const std::set<std::string> got(names.begin(), names.end());
  EXPECT_EQ(got, (std::set<std::string>{"ctrl_cycle_median_ms", "ctrl_cycle_p99_ms", "physics_step_median_ms",
                                        "realtime_factor", "wall_time_s", "controller_share"}));
}

// A shard still being written: its running run is left out and counted, merged once done.
TEST(ShardMerge, RunningRunsAreReportedAndMergedLater) {
  TempDir dir;
  addDoneRun(dir.file("a.db"), "h1", 3, 0.011);
  ResultsDatabase shard = ResultsDatabase::open(dir.file("a.db"));
  const int64_t e = shard.ensureExperiment(experiment());
  const RunClaim claim = shard.claimRun(e, "h2", "{}", 0, false);
  ResultsDatabase out = ResultsDatabase::open(dir.file("out.db"));
  const ShardMergeResult first = mergeShard(out, dir.file("a.db"));
  EXPECT_EQ(first.added, 1);
  EXPECT_EQ(first.running, 1);
  EXPECT_EQ(one(dir.file("out.db"), "SELECT COUNT(*) FROM runs WHERE config_hash = 'h2'"), "0");
  EXPECT_EQ(runMergeCommand({dir.file("out.db"), {dir.file("a.db")}}), 1);
  shard.finishRun(claim.run_id, resultJson(4, 0.012, 1.0));
  const ShardMergeResult second = mergeShard(out, dir.file("a.db"));
  EXPECT_EQ(second.added, 1);
  EXPECT_EQ(second.running, 0);
  EXPECT_EQ(second.unchanged, 1);
  EXPECT_EQ(one(dir.file("out.db"), "SELECT dcm_error_rms_m FROM results WHERE config_hash = 'h2'"), "0.012");
}

// A run that errored in one merge and succeeded later (--retry-failed on its shard) replaces it.
TEST(ShardMerge, ALaterSuccessReplacesAnError) {
  TempDir dir;
  ResultsDatabase shard = ResultsDatabase::open(dir.file("a.db"));
  const int64_t e = shard.ensureExperiment(experiment());
  const RunClaim claim = shard.claimRun(e, "h1", "{}", 0, false);
  shard.failRun(claim.run_id, "exit code 1");
  ResultsDatabase out = ResultsDatabase::open(dir.file("out.db"));
  EXPECT_EQ(mergeShard(out, dir.file("a.db")).added, 1);
  EXPECT_EQ(one(dir.file("out.db"), "SELECT status || ' ' || error FROM runs"), "error exit code 1");
  const RunClaim retry = shard.claimRun(e, "h1", "{}", 0, true);
  ASSERT_EQ(retry.action, RunClaim::Action::kRun);
  shard.finishRun(retry.run_id, resultJson(3, 0.011, 1.0));
  EXPECT_EQ(mergeShard(out, dir.file("a.db")).updated, 1);
  EXPECT_EQ(one(dir.file("out.db"), "SELECT status || ' ' || dcm_error_rms_m FROM results"), "done 0.011");
  EXPECT_EQ(one(dir.file("out.db"), "SELECT COUNT(*) FROM metrics"), "4");
}

TEST(MergeCommand, ABadShardWritesNothing) {
  TempDir dir;
  addDoneRun(dir.file("a.db"), "h1", 3, 0.011);
  std::ofstream(dir.file("bad.db")) << "not a database";
  EXPECT_EQ(runMergeCommand({dir.file("out.db"), {dir.file("a.db"), dir.file("bad.db")}}), 2);
  EXPECT_FALSE(fs::exists(dir.file("out.db")));
  EXPECT_EQ(runMergeCommand({dir.file("a.db"), {dir.file("a.db")}}), 2);
}

TEST(MergeCommand, AMissingShardIsSkippedAndReported) {
  TempDir dir;
  addDoneRun(dir.file("a.db"), "h1", 3, 0.011);
  EXPECT_EQ(runMergeCommand({dir.file("out.db"), {dir.file("a.db"), dir.file("never-ran.db")}}), 1);
  EXPECT_EQ(one(dir.file("out.db"), "SELECT COUNT(*) FROM runs WHERE status = 'done'"), "1");
}

TEST(ShardMerge, EveryTableOfTheSchemaIsMerged) {
  std::set<std::string> schema;
  for (const SchemaTable& table : ResultsDatabase::schemaTables()) schema.insert(table.name);
  const std::vector<std::string> merged = mergedTables();
  EXPECT_EQ(std::set<std::string>(merged.begin(), merged.end()), schema);
  EXPECT_EQ(merged.size(), schema.size()) << "a table merged by two rules";
  EXPECT_TRUE(schema.count("tunings") && schema.count("tune_evaluations") && schema.count("runs"));
}

// Tunings by spec hash under the output's own ids (both shards have a tuning 1), evaluations with
// them; a longer run of the same tuning replaces a shorter one, a shorter one changes nothing,
// evaluations that disagree are a conflict (the output's kept), a running tuning waits.
TEST(ShardMerge, TuningsMergeBySpecHashWithTheirEvaluationsUnderNewIds) {
  TempDir dir;
  addDoneRun(dir.file("a.db"), "h1", 3, 0.011);
  addTuning(dir.file("a.db"), "spec-a", {0.3, 0.2});
  addTuning(dir.file("b.db"), "spec-b", {0.5, 0.4, 0.6});
  addTuning(dir.file("b.db"), "spec-a", {0.3, 0.2});
  EXPECT_EQ(one(dir.file("b.db"), "SELECT id FROM tunings WHERE spec_hash = 'spec-b'"), "1");
  EXPECT_EQ(runMergeCommand({dir.file("out.db"), {dir.file("a.db"), dir.file("b.db")}}), 0);
  EXPECT_EQ(tuningRows(dir.file("out.db")), tuningRows(dir.file("b.db")));  // spec-a, equal in both, once
  EXPECT_EQ(one(dir.file("out.db"), "SELECT id FROM tunings WHERE spec_hash = 'spec-a'"), "1");
  EXPECT_EQ(one(dir.file("out.db"), "SELECT id FROM tunings WHERE spec_hash = 'spec-b'"), "2");
  EXPECT_EQ(one(dir.file("out.db"), "SELECT COUNT(*) FROM tune_evaluations e JOIN tunings t ON t.id = e.tuning_id"
                                    " WHERE t.spec_hash = 'spec-b'"),
            "3");

  addTuning(dir.file("longer.db"), "spec-a", {0.3, 0.2, 0.1, 0.15});
  addTuning(dir.file("other.db"), "spec-a", {0.3, 0.25});
  addTuning(dir.file("running.db"), "spec-c", {0.7}, "running");
  ResultsDatabase out = ResultsDatabase::open(dir.file("out.db"));
  const ShardMergeResult longer = mergeShard(out, dir.file("longer.db"));
  EXPECT_TRUE(longer.has_tunings);
  EXPECT_EQ(longer.tunings_updated, 1);
  EXPECT_EQ(one(dir.file("out.db"), "SELECT best_evaluation || ' ' || COUNT(*) FROM tunings t JOIN tune_evaluations e"
                                    " ON e.tuning_id = t.id WHERE t.spec_hash = 'spec-a'"),
            "2 4");
  EXPECT_EQ(mergeShard(out, dir.file("a.db")).tunings_unchanged, 1);  // its two are the first of the four
  const ShardMergeResult other = mergeShard(out, dir.file("other.db"));
  ASSERT_EQ(other.tuning_conflicts.size(), 1u);
  EXPECT_EQ(other.tuning_conflicts[0].spec_hash, "spec-a");
  EXPECT_EQ(other.tuning_conflicts[0].differences, "4 evaluations vs 2, first differing #1");
  const ShardMergeResult running = mergeShard(out, dir.file("running.db"));
  EXPECT_EQ(running.tunings_running, 1);
  EXPECT_EQ(one(dir.file("out.db"), "SELECT COUNT(*) FROM tunings WHERE spec_hash = 'spec-c'"), "0");
  EXPECT_EQ(runMergeCommand({dir.file("out.db"), {dir.file("running.db")}}), 1);
  EXPECT_EQ(runMergeCommand({dir.file("out.db"), {dir.file("other.db")}}), 1);
  const std::string before = dump(dir.file("out.db"));
  EXPECT_EQ(runMergeCommand({dir.file("out.db"), {dir.file("a.db"), dir.file("b.db"), dir.file("longer.db")}}), 0);
  EXPECT_EQ(dump(dir.file("out.db")), before) << "merging again changed the output";
}

// The report's tunings, each without its id (the merged database numbers them anew), sorted.
std::vector<std::string> reportedTunings(const std::string& db, const std::string& out_dir) {
  EXPECT_EQ(runReportCommand({db, out_dir, ""}), 0) << db;
  std::vector<std::string> list;
  for (const YAML::Node& tuning : YAML::LoadFile(out_dir + "/report.json")["tunings"]) {
    std::map<std::string, std::string> fields;
    for (const auto& field : tuning)
      if (field.first.as<std::string>() != "id") fields[field.first.as<std::string>()] = YAML::Dump(field.second);
    std::string text;
    for (const auto& [key, value] : fields) text += key + "=" + value + "; ";
    list.push_back(text);
  }
  std::sort(list.begin(), list.end());
  return list;
}

// Two real tunings (0.5 s runs of a one-step staircase, budgets of 3), one per shard, both with
// tuning id 1: the merged database holds both with all their evaluations and runs, `stairlab
// report` on it reports the two tunings its shards report, and the shards are not written.
TEST(ShardMerge, MergedTuningsReportWhatTheirShardsReport) {
  ASSERT_TRUE(fs::exists(stairlabBinary())) << stairlabBinary() << " missing: build the stairlab target first";
  TempDir dir;
  const std::string scene = "scene: {file: " + std::string(STAIRLAB_SOURCE_DIR) +
                            "/assets/scenes/airbus-staircase.yaml, num_steps: 1}\nsimulation: {duration_s: 0.5}\n";
  const std::string one_gain = dir.file("one-gain.yaml"), two_gains = dir.file("two-gains.yaml");
  std::ofstream(one_gain) << "name: one-gain\n" << scene
                          << "tune:\n  variables:\n    stabilizer.dcm.kp: {low: 1, high: 30, log: true}\n";
  std::ofstream(two_gains) << "name: two-gains\n" << scene
                           << "tune:\n  variables:\n    stabilizer.dcm.kp: {low: 1, high: 30, log: true}\n"
                              "    stabilizer.dcm.kz: {low: 0.1, high: 20, log: true}\n";
  TuneOptions o;
  o.executable = stairlabBinary();
  o.jobs = 1;
  o.budget = 3;
  o.experiment_path = one_gain;
  o.algorithm = "LN_SBPLX";  // one variable: LN_BOBYQA (the default) cannot
  o.db_path = dir.file("shard-0.db");
  ASSERT_EQ(runTuneCommand(o), 0);
  o.experiment_path = two_gains;
  o.algorithm = "";
  o.db_path = dir.file("shard-1.db");
  ASSERT_EQ(runTuneCommand(o), 0);
  const std::vector<std::string> shards = {dir.file("shard-0.db"), dir.file("shard-1.db")};
  for (const std::string& shard : shards) EXPECT_EQ(one(shard, "SELECT group_concat(id) FROM tunings"), "1") << shard;
  std::map<std::string, std::string> bytes;
  for (const std::string& shard : shards) bytes[shard] = readBytes(shard);

  const std::string merged = dir.file("merged/out.db");
  int code = -1;
  const std::string log = stderrOf([&] { return runMergeCommand({merged, shards}); }, code);
  EXPECT_EQ(code, 0) << log;
  EXPECT_NE(log.find("merge: " + shards[1] + ": tunings: 1 added, 0 updated, 0 unchanged"), std::string::npos) << log;
  for (const std::string& shard : shards) {
    EXPECT_EQ(readBytes(shard), bytes[shard]) << shard << " was written";
    EXPECT_FALSE(fs::exists(shard + "-wal") || fs::exists(shard + "-shm")) << shard << ": reading it left -wal/-shm";
  }
  const std::vector<std::string> rows0 = tuningRows(shards[0]), rows1 = tuningRows(shards[1]);
  EXPECT_EQ(rows0.size(), 3u);
  EXPECT_EQ(tuningRows(merged), joinedSorted(rows0, rows1));
  EXPECT_EQ(one(merged, "SELECT COUNT(DISTINCT id) FROM tunings"), "2");
  EXPECT_EQ(one(merged, "SELECT COUNT(*) FROM tune_evaluations e LEFT JOIN tunings t ON t.id = e.tuning_id WHERE t.id IS NULL"),
            "0");
  const auto lines = [](const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_EQ(lines(doneMetrics(merged)), joinedSorted(lines(doneMetrics(shards[0])), lines(doneMetrics(shards[1]))));

  const std::vector<std::string> reported0 = reportedTunings(shards[0], dir.file("report-0"));
  const std::vector<std::string> reported1 = reportedTunings(shards[1], dir.file("report-1"));
  ASSERT_EQ(reported0.size(), 1u);
  ASSERT_EQ(reported1.size(), 1u);
  EXPECT_NE(reported0[0].find("algorithm=LN_SBPLX"), std::string::npos) << reported0[0];
  EXPECT_NE(reported0[0].find("evaluations=3"), std::string::npos) << reported0[0];
  EXPECT_EQ(reportedTunings(merged, dir.file("report-merged")), joinedSorted(reported0, reported1));
  const std::string before = dump(merged);
  EXPECT_EQ(runMergeCommand({merged, shards}), 0);
  EXPECT_EQ(dump(merged), before);
}

TEST(MergeCommand, AShardWithATableOutsideTheSchemaIsRefused) {
  TempDir dir;
  addDoneRun(dir.file("a.db"), "h1", 3, 0.011);
  addDoneRun(dir.file("notes.db"), "h2", 4, 0.012);
  { ResultsDatabase::open(dir.file("notes.db")).query("CREATE TABLE notes (run_id INTEGER, text TEXT)"); }
  int code = -1;
  const std::string log =
      stderrOf([&] { return runMergeCommand({dir.file("out/m.db"), {dir.file("a.db"), dir.file("notes.db")}}); }, code);
  EXPECT_EQ(code, 2);
  EXPECT_EQ(log, "stairlab: merge: " + dir.file("notes.db") +
                     ": table 'notes' is not in the stairlab schema (experiments, runs, parameters, metrics, result_columns,"
                     " tunings, tune_evaluations): merging would drop its rows; nothing merged\n");
  EXPECT_FALSE(fs::exists(dir.file("out")));

  addTuning(dir.file("unhashed.db"), "spec-a", {0.3});
  { ResultsDatabase::open(dir.file("unhashed.db")).query("UPDATE tunings SET spec_hash = NULL"); }
  EXPECT_EQ(stderrOf([&] { return runMergeCommand({dir.file("out/m.db"), {dir.file("unhashed.db")}}); }, code),
            "stairlab: merge: " + dir.file("unhashed.db") +
                ": table 'tunings': row id 1 has no spec_hash, expected the hash `stairlab tune` writes; nothing merged\n");
  EXPECT_EQ(code, 2);
  EXPECT_FALSE(fs::exists(dir.file("out")));
}

// Files that are not intact stairlab databases, as shard or as output: refused in one line before
// anything is written; each stays byte-identical in its journal mode, with no -wal or -shm beside
// it, and no output (nor its folder) is made.
TEST(MergeCommand, ForeignAndCorruptFilesAreRefusedUntouched) {
  TempDir dir;
  addDoneRun(dir.file("a.db"), "h1", 3, 0.011);
  const std::string foreign = dir.file("foreign.db");  // rollback journal, user_version 2, not ours
  ASSERT_EQ(std::system(("python3 -c \"import sqlite3; c = sqlite3.connect('" + foreign +
                         "'); c.execute('PRAGMA user_version = 2'); c.execute('CREATE TABLE experiments (x)'); c.commit()\"")
                            .c_str()),
            0);
  ASSERT_EQ(journalModeByte(foreign), 1);
  const std::string corrupt = dir.file("corrupt.db");
  for (int i = 0; i < 40; ++i) addDoneRun(corrupt, std::to_string(100 + i), 3 + i, 0.01);
  const int page = std::stoi(one(corrupt, "SELECT rootpage FROM sqlite_master WHERE name = 'metrics'"));
  {
    std::string bytes = readBytes(corrupt);
    ASSERT_GT(bytes.size(), static_cast<size_t>(page) * 4096);
    std::fill(bytes.begin() + (page - 1) * 4096, bytes.begin() + page * 4096, '\xff');
    std::ofstream(corrupt, std::ios::binary) << bytes;
  }
  const struct {
    std::vector<std::string> shards;
    std::string out, file, message;
  } cases[] = {
      {{dir.file("a.db"), foreign}, dir.file("new/out.db"), foreign,
       foreign + ": not a stairlab results database (table 'experiments' has columns x, expected id, name, file_path,"
                 " file_content, file_hash, created_at, git_commit, git_dirty, host, stairlab_version, bullet_version, compiler)"},
      {{dir.file("a.db")}, foreign, foreign, ""},
      {{dir.file("a.db"), corrupt}, dir.file("new/out.db"), corrupt,
       corrupt + ": fails SQLite's integrity check (*** in database main *** Page " + std::to_string(page) + ":"},
      {{dir.file("a.db")}, corrupt, corrupt, ""},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.out + " <- " + c.shards.back());
    const std::string before = readBytes(c.file);
    const int mode = journalModeByte(c.file);
    int code = -1;
    const std::string log = stderrOf([&] { return runMergeCommand({c.out, c.shards}); }, code);
    EXPECT_EQ(code, 2);
    EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
    EXPECT_NE(log.find("stairlab: merge: " + c.file + ": "), std::string::npos) << log;
    if (!c.message.empty()) {
      EXPECT_EQ(log.rfind("stairlab: merge: " + c.message, 0), 0u) << log;
    }
    EXPECT_EQ(readBytes(c.file), before);
    EXPECT_EQ(journalModeByte(c.file), mode);
    for (const char* suffix : {"-wal", "-shm", "-journal"}) EXPECT_FALSE(fs::exists(c.file + suffix)) << suffix;
    EXPECT_FALSE(fs::exists(dir.file("new")));
  }
}

// A new output is built beside its path: uncommitted, the temporary file, its -wal/-shm and the
// folders made for it go; committed, only the output is left.
TEST(MergeCommand, ANewOutputAppearsOnlyOnceComplete) {
  TempDir dir;
  const std::string target = dir.file("x/y/out.db");
  {
    NewDatabaseFile file(target);
    ResultsDatabase db = ResultsDatabase::open(file.path());
    EXPECT_TRUE(fs::exists(file.path() + "-wal"));
    EXPECT_FALSE(fs::exists(target));
  }
  EXPECT_FALSE(fs::exists(dir.file("x")));
  {
    NewDatabaseFile file(target);
    { ResultsDatabase::open(file.path()); }
    file.commit();
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.file("x/y")), fs::directory_iterator{}), 1);
  EXPECT_EQ(one(target, "SELECT COUNT(*) FROM runs"), "0");
  std::ofstream(dir.file("stale.db-wal")) << "left by a deleted database";
  int code = -1;
  addDoneRun(dir.file("a.db"), "h1", 3, 0.011);
  const std::string log = stderrOf([&] { return runMergeCommand({dir.file("stale.db"), {dir.file("a.db")}}); }, code);
  EXPECT_EQ(code, 2);
  EXPECT_EQ(log.rfind("stairlab: merge: " + dir.file("stale.db-wal") + ": exists without its database", 0), 0u) << log;
  EXPECT_FALSE(fs::exists(dir.file("stale.db")));
}

// A tmpfs of 1 MB on a fresh folder for the test's lifetime; mounted() is false where mounting is
// not allowed (no CAP_SYS_ADMIN), and the test then skips.
class SmallTmpfs {
 public:
  SmallTmpfs() {
    char pattern[] = "/tmp/stairlab-merge-full-XXXXXX";
    path_ = ::mkdtemp(pattern);
    mounted_ = ::mount("tmpfs", path_.c_str(), "tmpfs", 0, "size=1m") == 0;
  }
  ~SmallTmpfs() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
    fs::remove_all(path_);
  }
  bool mounted() const { return mounted_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool mounted_ = false;
};

// A merge that fails writing (a full file system) leaves no new file: exit 3, the folder as it was.
TEST(MergeCommand, AFailedWriteLeavesNoNewFile) {
  SmallTmpfs tmpfs;
  if (!tmpfs.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here";
  TempDir dir;
  for (int i = 0; i < 20; ++i) addDoneRun(dir.file("a.db"), std::to_string(100 + i), 3 + i, 0.01);
  {
    std::FILE* f = std::fopen((tmpfs.path() + "/filler").c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::setvbuf(f, nullptr, _IONBF, 0);
    const std::string block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size()) {
    }
    std::fclose(f);
  }
  int code = -1;
  const std::string log = stderrOf([&] { return runMergeCommand({tmpfs.path() + "/new/out.db", {dir.file("a.db")}}); }, code);
  EXPECT_EQ(code, 3) << log;
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(tmpfs.path())) left.push_back(entry.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"filler"});
}

TEST(SlurmScripts, ArrayOfShardsAndAMergeAfterIt) {
  TempDir dir;
  SlurmOptions o;
  o.experiment_path = kExperiment;
  o.args = {"stabilizer.dcm.kp=4,5", "simulation.duration_s=2"};
  o.db_path = dir.file("results/kp.db");
  o.tasks = 4;
  o.max_parallel = 2;
  o.cpus_per_task = 3;
  o.partition = "short";
  o.time = "1:00:00";
  o.executable = "/opt/stairlab/bin/stairlab";
  const SlurmLayout layout = writeSlurmScripts(o);
  EXPECT_EQ(layout.folder, dir.file("results/kp.slurm"));
  EXPECT_EQ(layout.config_hashes.size(), 2u * 2u * 2u);
  ASSERT_EQ(layout.shard_paths.size(), 4u);
  EXPECT_EQ(layout.shard_paths[3], dir.file("results/kp.slurm/shards/shard-3.db"));
  const std::string array = readText(layout.array_script);
  for (const std::string& line :
       {std::string("#SBATCH --array=0-3%2\n"), std::string("#SBATCH --cpus-per-task=3\n"),
        std::string("#SBATCH --partition=short\n"), std::string("#SBATCH --time=1:00:00\n"),
        "#SBATCH --output=" + layout.logs_folder + "/task-%A_%a.out\n",
        "exec '/opt/stairlab/bin/stairlab' sweep '" + kExperiment + "' 'stabilizer.dcm.kp=4,5' 'simulation.duration_s=2' --db \"" +
            layout.shards_folder + "/shard-${SLURM_ARRAY_TASK_ID}.db\" --shard \"${SLURM_ARRAY_TASK_ID}/4\" --jobs 3\n"})
    EXPECT_NE(array.find(line), std::string::npos) << line << "\nnot in:\n" << array;
  const std::string merge = readText(layout.merge_script);
  EXPECT_NE(merge.find("exec '/opt/stairlab/bin/stairlab' merge '" + dir.file("results/kp.db") + "' \"${shards[@]}\""),
            std::string::npos)
      << merge;
  EXPECT_NE(readText(layout.submit_script).find("--dependency=afterany:"), std::string::npos);
  for (const std::string& script : {layout.array_script, layout.merge_script, layout.submit_script})
    EXPECT_EQ(std::system(("bash -n '" + script + "'").c_str()), 0) << script;
  // The merge script names every shard: bash expands its list.
  const std::string list = dir.file("list.txt");
  ASSERT_EQ(std::system(("bash -c \"$(grep -E '^(shards|for)' '" + layout.merge_script +
                         "'); printf '%s\\n' \\\"\\${shards[@]}\\\"\" > '" + list + "'").c_str()),
            0);
  std::string expected;
  for (const std::string& shard : layout.shard_paths) expected += shard + "\n";
  EXPECT_EQ(readText(list), expected);
}

TEST(SlurmScripts, BadOptionsNameTheCommandLineAndWriteNothing) {
  TempDir dir;
  SlurmOptions o;
  o.experiment_path = kExperiment;
  o.db_path = dir.file("x.db");
  o.tasks = 4;
  const auto message = [&](SlurmOptions bad) {
    try {
      writeSlurmScripts(bad);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  SlurmOptions too_many = o;
  too_many.tasks = 13;
  EXPECT_EQ(message(too_many), "command line: slurm: --tasks 13: the sweep has 12 points, expected at most that many tasks");
  SlurmOptions bad_time = o;
  bad_time.time = "1 hour";
  EXPECT_EQ(message(bad_time).rfind("command line: slurm: --time '1 hour': expected minutes", 0), 0u);
  SlurmOptions spaced = o;
  spaced.db_path = dir.file("my results/x.db");
  EXPECT_EQ(message(spaced).rfind("command line: --db '" + dir.file("my results/x.db") + "': expected a path without spaces", 0), 0u);
  SlurmOptions wait_alone = o;
  wait_alone.wait = true;
  EXPECT_EQ(message(wait_alone), "command line: slurm: --wait: needs --submit");
  EXPECT_FALSE(fs::exists(dir.file("x.slurm")));
}

}  // namespace
}  // namespace stairlab
