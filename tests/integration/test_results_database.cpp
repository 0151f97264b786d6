// The results database on real SQLite files in a temporary directory: schema and version checks,
// the claim/finish state machine, the typed results view, concurrent writers (fork), runs killed
// inside finishRun, the query/export/runs commands, and reading that leaves no -wal or -shm file
// behind. Checked through the SQLite C API directly.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <signal.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <LinearMath/btScalar.h>
#include <gtest/gtest.h>

#include "runner/common/Json.h"
#include "runner/store/CompareCommand.h"
#include "runner/store/QueryCommands.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/store/SqliteHeapLimit.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/stairlab-db-XXXXXX";
    path_ = ::mkdtemp(pattern);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// A second, independent connection through the SQLite C API.
class Raw {
 public:
  explicit Raw(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK);
    sqlite3_busy_timeout(db_, 30000);
  }
  ~Raw() { sqlite3_close(db_); }
  void exec(const std::string& sql) {
    char* message = nullptr;
    ASSERT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message), SQLITE_OK) << (message ? message : "") << sql;
  }
  // The first column of every row, as text ("NULL" for NULL).
  std::vector<std::string> column(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sqlite3_errmsg(db_) << ": " << sql;
    std::vector<std::string> out;
    while (stmt && sqlite3_step(stmt) == SQLITE_ROW) {
      const unsigned char* text = sqlite3_column_text(stmt, 0);
      out.emplace_back(text ? reinterpret_cast<const char*>(text) : "NULL");
    }
    sqlite3_finalize(stmt);
    return out;
  }
  std::string scalar(const std::string& sql) {
    const std::vector<std::string> rows = column(sql);
    return rows.empty() ? "<no row>" : rows[0];
  }
  sqlite3* get() { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `stairlab run --json` output: params are text, metrics numbers except fall_reason.
std::string resultJson(double kp, double step_height_m, double dcm_error_rms_m, int fell) {
  JsonObject params, metrics;
  params.add("stabilizer.dcm.kp", jsonNumber(kp))
      .add("scene.step_height_m", jsonNumber(step_height_m))
      .add("robot.locked_joints", "[]")
      .add("simulation.seed", "3");
  metrics.add("fell", fell)
      .add("fall_reason", fell ? "base height below 0.5 m" : "")
      .add("dcm_error_rms_m", dcm_error_rms_m)
      .add("steps_completed", 4);
  JsonObject out;
  out.add("status", "done").add("experiment", "fig4").add("params", params).add("metrics", metrics);
  return out.str();
}

ExperimentInfo fig4() { return {"fig4", "experiments/fig4.yaml", "name: fig4\n", ""}; }

std::string hashOf(int i) { return ResultsDatabase::configHash("{\"stabilizer.dcm.kp\": " + std::to_string(i) + "}"); }

TEST(Sha256, PublishedTestVectors) {
  // FIPS 180-2 appendix B examples and the empty message: independent of this implementation.
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(ResultsDatabase, ConfigHashIgnoresTheCheckoutLocation) {
  const std::string root = STAIRLAB_SOURCE_DIR;
  const std::string here = "{\"robot.urdf\": \"" + root + "/assets/hrp4/hrp4.urdf\", \"stabilizer.dcm.kp\": 5}";
  const std::string relative = "{\"robot.urdf\": \"assets/hrp4/hrp4.urdf\", \"stabilizer.dcm.kp\": 5}";
  EXPECT_EQ(ResultsDatabase::configHash(here), ResultsDatabase::configHash(relative));
  EXPECT_EQ(ResultsDatabase::configHash(relative), sha256Hex(relative));
  EXPECT_NE(ResultsDatabase::configHash(relative),
            ResultsDatabase::configHash("{\"robot.urdf\": \"assets/hrp4/hrp4.urdf\", \"stabilizer.dcm.kp\": 6}"));
}

TEST(ResultsDatabase, NewFileGetsSchemaVersion2InWalMode) {
  TempDir dir;
  const std::string path = dir.file("x.db");
  { ResultsDatabase::open(path); }
  Raw raw(path);
  EXPECT_EQ(raw.scalar("PRAGMA user_version"), "2");
  EXPECT_EQ(raw.scalar("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(raw.column("SELECT name FROM sqlite_master WHERE type IN ('table', 'view') ORDER BY name"),
            (std::vector<std::string>{"experiments", "metrics", "parameters", "result_columns", "results", "runs"}));
  EXPECT_EQ(raw.column("SELECT name FROM pragma_table_info('results')"),
            (std::vector<std::string>{"run_id", "experiment", "status", "seed", "config_hash", "error"}));
  // The CHECK on status is real.
  EXPECT_NE(sqlite3_exec(raw.get(),
                         "INSERT INTO experiments VALUES (1, 'a', 'b', 'c', 'd', 'e', 'f', 0, 'h', 'i', 'j', 'k');"
                         "INSERT INTO runs (experiment_id, config_hash, config_json, seed, status) VALUES (1, 'h', '{}', 0, 'ok')",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  ResultsDatabase again = ResultsDatabase::open(path);  // reopening checks, does not recreate
  EXPECT_EQ(again.query("SELECT COUNT(*) FROM runs").rows[0][0].text, "0");
}

TEST(ResultsDatabase, ForeignFilesAreOneLineErrorsAndStayByteIdentical) {
  TempDir dir;
  const auto expectError = [](const std::string& path, const std::string& message, bool read_only) {
    const bool existed = fs::exists(path);
    const std::string before = existed ? readBytes(path) : "";
    try {
      read_only ? ResultsDatabase::openReadOnly(path) : ResultsDatabase::open(path);
      ADD_FAILURE() << path << " opened";
    } catch (const ResultsDatabaseError& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
    EXPECT_EQ(fs::exists(path), existed) << path;
    if (existed) {
      EXPECT_EQ(readBytes(path), before) << path;
    }
    EXPECT_FALSE(fs::exists(path + "-wal")) << path;
  };

  const std::string v7 = dir.file("v7.db");
  {
    Raw raw(v7);
    raw.exec("CREATE TABLE experiments (id INTEGER PRIMARY KEY); PRAGMA user_version = 7");
  }
  expectError(v7, v7 + ": results database schema version 7, this stairlab reads version 2", false);
  expectError(v7, v7 + ": results database schema version 7, this stairlab reads version 2", true);

  const std::string other = dir.file("other.db");
  {
    Raw raw(other);
    raw.exec("CREATE TABLE photos (id INTEGER PRIMARY KEY, path TEXT); INSERT INTO photos VALUES (1, 'a.jpg')");
  }
  expectError(other, other + ": not a stairlab results database (SQLite user_version 0, expected 2)", false);

  const std::string text = dir.file("notes.db");
  std::ofstream(text) << "kp: 5\nthis is not a database\n";
  expectError(text, text + ": not an SQLite file, expected a stairlab results database (schema version 2)", false);

  const std::string orphan = dir.file("missing/x.db");
  expectError(orphan, orphan + ": directory " + dir.file("missing") + " does not exist", false);
  EXPECT_FALSE(fs::exists(dir.file("missing")));

  const std::string absent = dir.file("absent.db");
  expectError(absent, absent + ": no such results database", true);
}

// A file of the right user_version whose tables are not the schema's is not a stairlab database:
// refused before anything (its journal mode included) is changed. The schema's tables are read
// from its own SQL; the tuning tables are optional.
TEST(ResultsDatabase, AVersion2FileWithOtherTablesIsRefusedUntouched) {
  TempDir dir;
  const std::string path = dir.file("v2.db");
  {
    Raw raw(path);
    raw.exec("PRAGMA user_version = 2; CREATE TABLE experiments (x); CREATE TABLE notes (y)");
  }
  const std::string before = readBytes(path);
  const std::string message = path + ": not a stairlab results database (table 'experiments' has columns x, expected id, "
                                     "name, file_path, file_content, file_hash, created_at, git_commit, git_dirty, host, "
                                     "stairlab_version, bullet_version, compiler)";
  for (const bool read_only : {false, true}) {
    try {
      read_only ? ResultsDatabase::openReadOnly(path) : ResultsDatabase::open(path);
      ADD_FAILURE() << "opened";
    } catch (const ResultsDatabaseError& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
    try {
      ResultsDatabase::checkBeforeWriting(path);
      ADD_FAILURE() << "checked";
    } catch (const ResultsDatabaseError& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  }
  EXPECT_EQ(readBytes(path), before);
  EXPECT_EQ(Raw(path).scalar("PRAGMA journal_mode"), "delete");
  EXPECT_FALSE(fs::exists(path + "-wal"));

  const std::string partial = dir.file("partial.db");
  {
    Raw raw(partial);
    raw.exec("PRAGMA user_version = 2; CREATE TABLE experiments (id, name, file_path, file_content, file_hash, created_at,"
             " git_commit, git_dirty, host, stairlab_version, bullet_version, compiler)");
  }
  try {
    ResultsDatabase::open(partial);
    ADD_FAILURE() << "opened";
  } catch (const ResultsDatabaseError& e) {
    EXPECT_EQ(std::string(e.what()), partial + ": not a stairlab results database (no table 'runs', expected experiments, runs,"
                                               " parameters, metrics, result_columns)");
  }

  std::vector<std::string> names;
  for (const SchemaTable& t : ResultsDatabase::schemaTables()) names.push_back(t.name + (t.optional ? "?" : ""));
  EXPECT_EQ(names, (std::vector<std::string>{"experiments", "runs", "parameters", "metrics", "result_columns", "tunings?",
                                             "tune_evaluations?"}));
  // Absent or empty: nothing to check, nothing made.
  EXPECT_NO_THROW(ResultsDatabase::checkBeforeWriting(dir.file("absent.db")));
  EXPECT_FALSE(fs::exists(dir.file("absent.db")));
  std::ofstream(dir.file("empty.db")).close();
  EXPECT_NO_THROW(ResultsDatabase::checkBeforeWriting(dir.file("empty.db")));
  EXPECT_EQ(fs::file_size(dir.file("empty.db")), 0u);
}

TEST(ResultsDatabase, ClaimFinishSkipRetryInterrupted) {
  TempDir dir;
  ResultsDatabase db = ResultsDatabase::open(dir.file("x.db"));
  const int64_t experiment = db.ensureExperiment(fig4());
  EXPECT_EQ(db.ensureExperiment(fig4()), experiment);
  EXPECT_NE(db.ensureExperiment({"fig4", "experiments/fig4.yaml", "name: fig4\nsweep: {}\n", ""}), experiment);

  using A = RunClaim::Action;
  const RunClaim first = db.claimRun(experiment, hashOf(1), "{}", 7, false);
  EXPECT_EQ(first.action, A::kRun);
  EXPECT_EQ(first.previous_status, "");
  // Running by this (live) process: another claim skips it.
  const RunClaim busy = db.claimRun(experiment, hashOf(1), "{}", 7, true);
  EXPECT_EQ(busy.action, A::kSkip);
  EXPECT_EQ(busy.previous_status, "running");
  EXPECT_EQ(busy.run_id, first.run_id);

  db.finishRun(first.run_id, resultJson(5.0, 0.15, 0.01, 0));
  const RunClaim done = db.claimRun(experiment, hashOf(1), "{}", 7, true);
  EXPECT_EQ(done.action, A::kSkip);
  EXPECT_EQ(done.previous_status, "done");
  EXPECT_THROW(db.finishRun(first.run_id, resultJson(5.0, 0.15, 0.01, 0)), ResultsDatabaseError);

  const RunClaim second = db.claimRun(experiment, hashOf(2), "{}", 8, false);
  db.failRun(second.run_id, "stairlab: key 'x': expected a number\nsecond line");
  EXPECT_EQ(db.query("SELECT status, error FROM runs WHERE id = " + std::to_string(second.run_id)).rows[0][1].text,
            "stairlab: key 'x': expected a number second line");
  EXPECT_EQ(db.claimRun(experiment, hashOf(2), "{}", 8, false).action, A::kSkip);
  const RunClaim retried = db.claimRun(experiment, hashOf(2), "{}", 8, true);
  EXPECT_EQ(retried.action, A::kRun);
  EXPECT_EQ(retried.previous_status, "error");
  EXPECT_EQ(retried.run_id, second.run_id);

  db.interruptRun(retried.run_id);
  const RunClaim resumed = db.claimRun(experiment, hashOf(2), "{}", 8, false);
  EXPECT_EQ(resumed.action, A::kRun);
  EXPECT_EQ(resumed.previous_status, "interrupted");
  const QueryResult row = db.query("SELECT status, error, ended_at, pid FROM runs WHERE id = " + std::to_string(second.run_id));
  EXPECT_EQ(row.rows[0][0].text, "running");
  EXPECT_EQ(row.rows[0][1].type, QueryCell::Type::kNull);
  EXPECT_EQ(row.rows[0][2].type, QueryCell::Type::kNull);
  EXPECT_EQ(row.rows[0][3].text, std::to_string(::getpid()));

  const std::map<std::string, int> counts = db.statusCounts(experiment);
  EXPECT_EQ(counts.at("done"), 1);
  EXPECT_EQ(counts.at("running"), 1);
  EXPECT_EQ(counts.at("error") + counts.at("interrupted") + counts.at("queued"), 0);
}

TEST(ResultsDatabase, StaleRunningRunOfADeadProcessIsReclaimed) {
  TempDir dir;
  const std::string path = dir.file("x.db");
  ResultsDatabase db = ResultsDatabase::open(path);
  const int64_t experiment = db.ensureExperiment(fig4());
  const RunClaim claim = db.claimRun(experiment, hashOf(1), "{}", 1, false);

  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);  // reaped: kill(child, 0) now fails with ESRCH
  Raw raw(path);
  raw.exec("UPDATE runs SET pid = " + std::to_string(child) + " WHERE id = " + std::to_string(claim.run_id));
  const RunClaim stale = db.claimRun(experiment, hashOf(1), "{}", 1, false);
  EXPECT_EQ(stale.action, RunClaim::Action::kRun);
  EXPECT_EQ(stale.previous_status, "running");
  EXPECT_EQ(raw.scalar("SELECT pid FROM runs"), std::to_string(::getpid()));

  // A run held by a process on another host is never taken over: its pid means nothing here.
  raw.exec("UPDATE runs SET pid = " + std::to_string(child) + ", host = 'elsewhere'");
  EXPECT_EQ(db.claimRun(experiment, hashOf(1), "{}", 1, false).action, RunClaim::Action::kSkip);
}

TEST(ResultsDatabase, FinishRunWritesTypedParametersAndMetrics) {
  TempDir dir;
  const std::string path = dir.file("x.db");
  ResultsDatabase db = ResultsDatabase::open(path);
  const int64_t experiment = db.ensureExperiment(fig4());
  const RunClaim claim = db.claimRun(experiment, hashOf(1), "{}", 3, false);
  db.finishRun(claim.run_id, resultJson(5.0, 0.15, 0.0123, 1));

  Raw raw(path);
  EXPECT_EQ(raw.scalar("SELECT status FROM runs"), "done");
  EXPECT_NE(raw.scalar("SELECT ended_at FROM runs"), "NULL");
  EXPECT_EQ(raw.column("SELECT key || '=' || value_text || ':' || typeof(value_real) FROM parameters ORDER BY key"),
            (std::vector<std::string>{"robot.locked_joints=[]:null", "scene.step_height_m=0.15:real",
                                      "simulation.seed=3:real", "stabilizer.dcm.kp=5:real"}));
  EXPECT_EQ(raw.column("SELECT name || ':' || typeof(value_real) || ':' || typeof(value_text) FROM metrics ORDER BY name"),
            (std::vector<std::string>{"dcm_error_rms_m:real:null", "fall_reason:null:text", "fell:real:null",
                                      "steps_completed:real:null"}));
  EXPECT_EQ(raw.scalar("SELECT value_real FROM metrics WHERE name = 'dcm_error_rms_m'"), "0.0123");

  // Provenance of the experiment row.
  EXPECT_EQ(raw.scalar("SELECT bullet_version FROM experiments"),
            std::to_string(BT_BULLET_VERSION / 100) + "." + std::to_string(BT_BULLET_VERSION % 100));
  EXPECT_EQ(raw.scalar("SELECT stairlab_version FROM experiments"), STAIRLAB_VERSION);
  EXPECT_EQ(raw.scalar("SELECT length(git_commit) = 40 OR git_commit = 'unknown' FROM experiments"), "1");
  EXPECT_EQ(raw.scalar("SELECT created_at GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]T*Z' FROM experiments"), "1");
  EXPECT_EQ(raw.scalar("SELECT file_hash FROM experiments"), sha256Hex("name: fig4\n"));

  // Malformed output writes nothing and leaves the run running.
  const RunClaim other = db.claimRun(experiment, hashOf(2), "{}", 3, false);
  EXPECT_THROW(db.finishRun(other.run_id, "{\"status\": \"done\", \"params\": {}, "), ResultsDatabaseError);
  EXPECT_THROW(db.finishRun(other.run_id, "{\"params\": {}, \"metrics\": {\"fell\": true}}"), ResultsDatabaseError);
  EXPECT_THROW(db.finishRun(other.run_id, "{\"params\": {}}"), ResultsDatabaseError);
  EXPECT_EQ(raw.scalar("SELECT status FROM runs WHERE id = " + std::to_string(other.run_id)), "running");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM metrics WHERE run_id = " + std::to_string(other.run_id)), "0");
}

TEST(ResultsDatabase, ResultsViewHasOneTypedColumnPerLeaf) {
  TempDir dir;
  const std::string path = dir.file("x.db");
  ResultsDatabase db = ResultsDatabase::open(path);
  const int64_t experiment = db.ensureExperiment(fig4());
  const double kp[] = {1.0, 2.0, 3.0, 4.0};
  const double dcm[] = {0.04, 0.01, 0.03, 0.02};
  const int fell[] = {0, 0, 1, 0};
  const double step_height_m[] = {0.1, 0.15, 0.2, 0.25};
  for (int i = 0; i < 4; ++i) {
    const RunClaim c = db.claimRun(experiment, hashOf(i), "{}", i, false);
    db.finishRun(c.run_id, resultJson(kp[i], step_height_m[i], dcm[i], fell[i]));
  }
  db.claimRun(experiment, hashOf(9), "{}", 9, false);  // still running: a row with NULL results

  Raw raw(path);
  EXPECT_EQ(raw.column("SELECT name FROM pragma_table_info('results')"),
            (std::vector<std::string>{"run_id", "experiment", "status", "seed", "config_hash", "error", "kp", "step_height_m",
                                      "locked_joints", "simulation_seed", "fell", "fall_reason", "dcm_error_rms_m",
                                      "steps_completed"}));
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM results"), "5");
  EXPECT_EQ(raw.column("SELECT DISTINCT typeof(kp) FROM results WHERE status = 'done'"), (std::vector<std::string>{"real"}));
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM results WHERE status = 'done' AND fell = CAST(fell AS INTEGER)"), "4");
  EXPECT_EQ(raw.scalar("SELECT typeof(locked_joints) FROM results WHERE run_id = 1"), "text");
  EXPECT_EQ(raw.scalar("SELECT typeof(kp) || typeof(fell) FROM results WHERE status = 'running'"), "nullnull");

  // The README's example, through the C API: kp, step height and DCM error of the runs that stood.
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw.get(),
                               "SELECT kp, step_height_m, dcm_error_rms_m FROM results WHERE fell = 0 ORDER BY dcm_error_rms_m",
                               -1, &stmt, nullptr),
            SQLITE_OK);
  std::vector<double> kps, steps, errors;
  while (sqlite3_step(stmt) == SQLITE_ROW) {
    for (int j = 0; j < 3; ++j) EXPECT_EQ(sqlite3_column_type(stmt, j), SQLITE_FLOAT);
    kps.push_back(sqlite3_column_double(stmt, 0));
    steps.push_back(sqlite3_column_double(stmt, 1));
    errors.push_back(sqlite3_column_double(stmt, 2));
  }
  sqlite3_finalize(stmt);
  EXPECT_EQ(kps, (std::vector<double>{2.0, 4.0, 1.0}));
  EXPECT_EQ(steps, (std::vector<double>{0.15, 0.25, 0.1}));
  EXPECT_EQ(errors, (std::vector<double>{0.01, 0.02, 0.04}));

  // A key seen for the first time adds a column; earlier runs read NULL there; a metric whose name
  // is taken by a parameter leaf gets the "metrics_" prefix; an existing column keeps its name.
  const RunClaim c = db.claimRun(experiment, hashOf(5), "{}", 5, false);
  db.finishRun(c.run_id,
               "{\"params\": {\"stabilizer.dcm.kp\": \"6\", \"gait.kp\": \"1\"}, \"metrics\": {\"kp\": 0.5, \"fell\": 0}}");
  const std::vector<std::string> columns = raw.column("SELECT name FROM pragma_table_info('results')");
  EXPECT_EQ(std::vector<std::string>(columns.begin() + 14, columns.end()),
            (std::vector<std::string>{"gait_kp", "metrics_kp"}));
  EXPECT_EQ(raw.scalar("SELECT kp || ',' || gait_kp || ',' || metrics_kp FROM results WHERE run_id = " +
                       std::to_string(c.run_id)),
            "6.0,1.0,0.5");
  EXPECT_EQ(raw.scalar("SELECT typeof(gait_kp) FROM results WHERE run_id = 1"), "null");
}

// Each child opens its own connection to `path` and claims and finishes the runs hashOf(i) for i
// in `indices`; it exits with the number it ran, or 255 on any exception (printed).
pid_t spawnWriter(const std::string& path, std::vector<int> indices) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  int executed = 0;
  try {
    ResultsDatabase db = ResultsDatabase::open(path);
    const int64_t experiment = db.ensureExperiment(fig4());
    for (const int i : indices) {
      const RunClaim c = db.claimRun(experiment, hashOf(i), "{}", static_cast<unsigned>(i), false);
      if (c.action != RunClaim::Action::kRun) continue;
      db.finishRun(c.run_id, resultJson(i, 0.1, 0.001 * i, i % 2));
      ++executed;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "writer %d: %s\n", ::getpid(), e.what());
    _exit(255);
  }
  _exit(executed);
}

int exitCode(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ResultsDatabase, TwoProcessesWriteConcurrentlyWithoutLockErrors) {
  TempDir dir;
  const std::string path = dir.file("x.db");  // created by the two writers at once
  std::vector<int> a, b;
  for (int i = 0; i < 50; ++i) {
    a.push_back(i);
    b.push_back(50 + i);
  }
  const pid_t pa = spawnWriter(path, a), pb = spawnWriter(path, b);
  EXPECT_EQ(exitCode(pa), 50);
  EXPECT_EQ(exitCode(pb), 50);
  Raw raw(path);
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM runs WHERE status = 'done'"), "100");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM runs"), "100");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM experiments"), "1");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM metrics"), "400");
}

TEST(ResultsDatabase, TwoProcessesOnTheSamePointsRunEachOnce) {
  TempDir dir;
  const std::string path = dir.file("x.db");
  std::vector<int> forward, backward;
  for (int i = 0; i < 60; ++i) {
    forward.push_back(i);
    backward.push_back(59 - i);
  }
  const pid_t pa = spawnWriter(path, forward), pb = spawnWriter(path, backward);
  const int ran_a = exitCode(pa), ran_b = exitCode(pb);
  EXPECT_EQ(ran_a + ran_b, 60) << ran_a << " + " << ran_b;
  ResultsDatabase db = ResultsDatabase::open(path);
  const std::map<std::string, int> counts = db.statusCounts(db.ensureExperiment(fig4()));
  EXPECT_EQ(counts.at("done"), 60);
  EXPECT_EQ(counts.at("running") + counts.at("error") + counts.at("interrupted") + counts.at("queued"), 0);
}

TEST(ResultsDatabase, FinishRunKilledMidTransactionLeavesNoHalfWrittenRun) {
  TempDir dir;
  const std::string path = dir.file("x.db");
  {
    ResultsDatabase db = ResultsDatabase::open(path);
    db.ensureExperiment(fig4());
  }
  // A trigger on the third metric makes finishRun spend seconds inside its transaction, after the
  // parameters and two metrics are written: the child is killed there. No connection is open
  // across fork() (SQLite forbids it).
  Raw(path).exec("CREATE TABLE filler (x INTEGER); WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c WHERE x < 400)"
           " INSERT INTO filler SELECT x FROM c;"
           "CREATE TRIGGER slow AFTER INSERT ON metrics WHEN NEW.name = 'dcm_error_rms_m' BEGIN"
           " SELECT COUNT(*) FROM filler a, filler b, filler c; END");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  if (child == 0) {
    ResultsDatabase db = ResultsDatabase::open(path);
    const RunClaim c = db.claimRun(1, hashOf(1), "{}", 1, false);
    const char byte = 1;
    if (write(ready[1], &byte, 1) != 1) _exit(1);
    db.finishRun(c.run_id, resultJson(5.0, 0.1, 0.01, 0));
    _exit(0);
  }
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "finishRun ended before the kill: the trigger is too fast";
  close(ready[0]);
  close(ready[1]);
  Raw raw(path);

  EXPECT_EQ(raw.scalar("SELECT status FROM runs"), "running");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM parameters"), "0");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM metrics"), "0");
  // The dead claimer's run is taken over and completed.
  raw.exec("DROP TRIGGER slow");
  ResultsDatabase db = ResultsDatabase::open(path);
  const RunClaim again = db.claimRun(1, hashOf(1), "{}", 1, false);
  ASSERT_EQ(again.action, RunClaim::Action::kRun);
  db.finishRun(again.run_id, resultJson(5.0, 0.1, 0.01, 0));
  EXPECT_EQ(raw.scalar("SELECT status || ':' || (SELECT COUNT(*) FROM metrics) FROM runs"), "done:4");
}

TEST(ResultsDatabase, FinishRunFailingMidTransactionRollsBack) {
  TempDir dir;
  const std::string path = dir.file("x.db");
  ResultsDatabase db = ResultsDatabase::open(path);
  const RunClaim c = db.claimRun(db.ensureExperiment(fig4()), hashOf(1), "{}", 1, false);
  Raw raw(path);
  raw.exec("CREATE TRIGGER refuse AFTER INSERT ON metrics WHEN NEW.name = 'dcm_error_rms_m' BEGIN"
           " SELECT RAISE(ABORT, 'disk full (simulated)'); END");
  try {
    db.finishRun(c.run_id, resultJson(5.0, 0.1, 0.01, 0));
    ADD_FAILURE() << "finishRun succeeded";
  } catch (const ResultsDatabaseError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": disk full (simulated)");
  }
  EXPECT_EQ(raw.scalar("SELECT status FROM runs"), "running");
  EXPECT_EQ(raw.scalar("SELECT (SELECT COUNT(*) FROM parameters) + (SELECT COUNT(*) FROM metrics)"), "0");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM result_columns"), "0");
  raw.exec("DROP TRIGGER refuse");
  db.finishRun(c.run_id, resultJson(5.0, 0.1, 0.01, 0));  // the connection is usable afterwards
  EXPECT_EQ(raw.scalar("SELECT status FROM runs"), "done");
}

// A database with two runs whose texts need quoting, a NULL, an integer and reals.
std::string knownDatabase(const TempDir& dir) {
  const std::string path = dir.file("known.db");
  ResultsDatabase db = ResultsDatabase::open(path);
  const int64_t experiment = db.ensureExperiment(fig4());
  const RunClaim a = db.claimRun(experiment, hashOf(1), "{}", 1, false);
  db.finishRun(a.run_id, "{\"params\": {\"stabilizer.dcm.kp\": \"5\", \"scene.step_height_m\": \"0.15\"},"
                         " \"metrics\": {\"fell\": 0, \"fall_reason\": \"\", \"dcm_error_rms_m\": 0.0125}}");
  const RunClaim b = db.claimRun(experiment, hashOf(2), "{}", 2, false);
  db.finishRun(b.run_id, "{\"params\": {\"stabilizer.dcm.kp\": \"12.5\", \"scene.step_height_m\": \"0.2\"},"
                         " \"metrics\": {\"fell\": 1, \"fall_reason\": \"slipped, \\\"left\\\"\\nfoot\", \"dcm_error_rms_m\": 0.5}}");
  return path;
}

const char* kKnownSql = "SELECT run_id, kp, step_height_m, fell, fall_reason, NULL AS missing FROM results ORDER BY run_id";

std::string captured(const std::function<int()>& command, int& code) {
  testing::internal::CaptureStdout();
  code = command();
  return testing::internal::GetCapturedStdout();
}

TEST(QueryCommands, TableCsvAndJsonOfAKnownDatabase) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  int code = -1;
  EXPECT_EQ(captured([&] { return runQueryCommand(path, kKnownSql, "csv"); }, code),
            "run_id,kp,step_height_m,fell,fall_reason,missing\n"
            "1,5,0.15,0,,\n"
            "2,12.5,0.2,1,\"slipped, \"\"left\"\"\nfoot\",\n");
  EXPECT_EQ(code, 0);
  EXPECT_EQ(captured([&] { return runQueryCommand(path, kKnownSql, "json"); }, code),
            "[\n"
            "  {\"run_id\": 1, \"kp\": 5, \"step_height_m\": 0.15, \"fell\": 0, \"fall_reason\": \"\", \"missing\": null},\n"
            "  {\"run_id\": 2, \"kp\": 12.5, \"step_height_m\": 0.2, \"fell\": 1, \"fall_reason\": "
            "\"slipped, \\\"left\\\"\\nfoot\", \"missing\": null}\n"
            "]\n");
  EXPECT_EQ(code, 0);
  // Numbers right-aligned, text left-aligned, NULL empty, widths from the widest cell.
  EXPECT_EQ(captured([&] {
              return runQueryCommand(path, "SELECT run_id, kp, status, NULL AS n FROM results ORDER BY run_id", "table");
            }, code),
            "run_id    kp  status  n\n"
            "------  ----  ------  -\n"
            "     1     5  done\n"
            "     2  12.5  done\n");
  EXPECT_EQ(code, 0);
}

// The table prints a metric column's reals at the decimals of the metric's unit (m 6, s 3, as a
// trace column); a parameter, a metric of unit "1", an alias, and every CSV or JSON value keep the
// text that round-trips.
TEST(QueryCommands, TablePrintsMetricsAtTheirUnitsDecimals) {
  TempDir dir;
  const std::string path = dir.file("decimals.db");
  {
    ResultsDatabase db = ResultsDatabase::open(path);
    const RunClaim c = db.claimRun(db.ensureExperiment(fig4()), hashOf(1), "{}", 1, false);
    db.finishRun(c.run_id, "{\"params\": {\"stabilizer.dcm.kp\": \"0.123456789\"}, \"metrics\": {\"fell\": 0,"
                           " \"dcm_error_rms_m\": 0.007417799403456025, \"fall_time_s\": 1.23456,"
                           " \"realtime_factor\": 1.9056896684516549}}");
  }
  const std::string sql = "SELECT run_id, kp, dcm_error_rms_m, fall_time_s, realtime_factor, dcm_error_rms_m AS e FROM results";
  int code = -1;
  EXPECT_EQ(captured([&] { return runQueryCommand(path, sql, "table"); }, code),
            "run_id           kp  dcm_error_rms_m  fall_time_s     realtime_factor                     e\n"
            "------  -----------  ---------------  -----------  ------------------  --------------------\n"
            "     1  0.123456789         0.007418        1.235  1.9056896684516549  0.007417799403456025\n");
  EXPECT_EQ(code, 0);
  EXPECT_EQ(captured([&] { return runQueryCommand(path, sql, "csv"); }, code),
            "run_id,kp,dcm_error_rms_m,fall_time_s,realtime_factor,e\n"
            "1,0.123456789,0.007417799403456025,1.23456,1.9056896684516549,0.007417799403456025\n");
  EXPECT_NE(captured([&] { return runQueryCommand(path, sql, "json"); }, code).find("\"dcm_error_rms_m\": 0.007417799403456025"),
            std::string::npos);
  EXPECT_NE(captured([&] { return runRunsCommand(path); }, code).find("     1     1         0.007418\n"), std::string::npos);
}

// The read-only commands leave no -wal or -shm beside a database that had none (SQLite's read-only
// connections make them and cannot remove them); beside one a writer holds open, they leave the
// writer's alone.
TEST(QueryCommands, ReadingLeavesNoWalOrShmFilesBehind) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  const std::string other = dir.file("other.db");
  fs::copy_file(path, other);
  const auto sidecars = [&](const std::string& db) { return fs::exists(db + "-wal") || fs::exists(db + "-shm"); };
  ASSERT_FALSE(sidecars(path));
  const std::string before = readBytes(path);
  int code = -1;
  const std::vector<std::pair<std::string, std::function<int()>>> commands = {
      {"query", [&] { return runQueryCommand(path, kKnownSql, "csv"); }},
      {"export", [&] { return runExportCommand(path, dir.file("r.csv"), "fell = 0"); }},
      {"runs", [&] { return runRunsCommand(path); }},
      {"compare", [&] { return runCompareCommand({path, other, "", "", 40}); }},
      {"openReadOnly", [&] { ResultsDatabase::openReadOnly(path).query("SELECT COUNT(*) FROM results"); return 0; }},
  };
  for (const auto& [name, command] : commands) {
    captured(command, code);
    EXPECT_EQ(code, 0) << name;
    EXPECT_FALSE(sidecars(path)) << name << " left -wal/-shm beside the database";
    EXPECT_FALSE(sidecars(other)) << name;
  }
  EXPECT_EQ(readBytes(path), before);

  ResultsDatabase writer = ResultsDatabase::open(path);
  writer.query("SELECT COUNT(*) FROM runs");
  ASSERT_TRUE(sidecars(path));
  EXPECT_EQ(captured([&] { return runQueryCommand(path, "SELECT COUNT(*) AS n FROM runs", "csv"); }, code), "n\n2\n");
  EXPECT_TRUE(fs::exists(path + "-wal") && fs::exists(path + "-shm")) << "the writer's files were removed";
  const RunClaim claim = writer.claimRun(writer.ensureExperiment(fig4()), hashOf(3), "{}", 3, false);
  EXPECT_EQ(claim.action, RunClaim::Action::kRun);
  EXPECT_EQ(captured([&] { return runQueryCommand(path, "SELECT COUNT(*) AS n FROM runs", "csv"); }, code), "n\n3\n");
}

TEST(QueryCommands, SqlErrorsAndWritesAreOneLineErrorsWithExitCode2) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  const std::string before = readBytes(path);
  for (const char* sql : {"SELEC kp FROM results", "SELECT nope FROM results", "DELETE FROM runs",
                          "SELECT 1; SELECT 2"}) {
    testing::internal::CaptureStderr();
    int code = -1;
    const std::string out = captured([&] { return runQueryCommand(path, sql, "table"); }, code);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(code, 2) << sql;
    EXPECT_EQ(out, "") << sql;
    EXPECT_EQ(err.rfind("stairlab: " + path + ": ", 0), 0u) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  EXPECT_EQ(readBytes(path), before);
  Raw raw(path);
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM runs"), "2");
}

// A comment after the statement is no second statement; a statement after a comment still is.
TEST(QueryCommands, TrailingCommentsAreAccepted) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  int code = -1;
  for (const char* sql : {"SELECT COUNT(*) AS n FROM runs; -- how many", "SELECT COUNT(*) AS n FROM runs -- how many",
                          "SELECT COUNT(*) AS n FROM runs; /* how many */ ;", "SELECT COUNT(*) AS n FROM runs; /* unclosed",
                          "SELECT COUNT(*) AS n FROM runs;\n-- one\n-- two\n"}) {
    EXPECT_EQ(captured([&] { return runQueryCommand(path, sql, "csv"); }, code), "n\n2\n") << sql;
    EXPECT_EQ(code, 0) << sql;
  }
  for (const char* sql : {"SELECT 1; -- one\nSELECT 2", "SELECT 1; /* one */ SELECT 2"}) {
    testing::internal::CaptureStderr();
    EXPECT_EQ(captured([&] { return runQueryCommand(path, sql, "csv"); }, code), "") << sql;
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(code, 2) << sql;
    EXPECT_NE(err.find("one SQL statement expected, found more after 'SELECT 1;'"), std::string::npos) << err;
  }
}

// A --where SQLite refuses is quoted as typed: the closing parenthesis stairlab adds is never cited.
TEST(QueryCommands, ExportWhereErrorsQuoteTheCondition) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  const std::string csv = dir.file("out.csv");
  const std::string form = ": expected an SQL condition on the results view's columns, e.g. \"fell = 0 AND kp > 5\"\n";
  for (const auto& [where, reason] : std::vector<std::pair<std::string, std::string>>{
           {"fell =", "incomplete condition (a syntax error at its end)"},
           {"kp > 5 AND", "incomplete condition (a syntax error at its end)"},
           {"(fell = 0", "incomplete condition (a syntax error at its end)"},
           {"fell = = 0", "near \"=\": syntax error (at '= 0')"},
           {"nope > 1", "no such column: nope (at 'nope > 1')"}}) {
    testing::internal::CaptureStderr();
    int code = -1;
    captured([&] { return runExportCommand(path, csv, where); }, code);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(code, 2) << where;
    EXPECT_EQ(err, "stairlab: " + path + ": option '--where' '" + where + "': " + reason + form);
    EXPECT_FALSE(fs::exists(csv)) << where;
  }
}

TEST(QueryCommands, ExportWritesTheWhereSelectionAtomically) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  const std::string csv = dir.file("out/stood.csv");
  int code = -1;
  captured([&] { return runExportCommand(path, csv, "fell = 0"); }, code);
  EXPECT_EQ(code, 0);
  const std::string text = readBytes(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "run_id,experiment,status,seed,config_hash,error,kp,step_height_m,fell,fall_reason,dcm_error_rms_m");
  EXPECT_EQ(text.substr(text.find('\n') + 1), "1,fig4,done,1," + hashOf(1) + ",,5,0.15,0,,0.0125\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.file("out")), fs::directory_iterator()), 1);

  testing::internal::CaptureStderr();
  captured([&] { return runExportCommand(path, csv, "fell = "); }, code);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("syntax error"), std::string::npos) << err;
  EXPECT_EQ(readBytes(csv), text);  // the earlier export is untouched
}

TEST(QueryCommands, RunsSummarisesCountsAndTheBestStandingRuns) {
  TempDir dir;
  const std::string path = dir.file("x.db");
  {
    ResultsDatabase db = ResultsDatabase::open(path);
    const int64_t experiment = db.ensureExperiment(fig4());
    const double dcm[] = {0.06, 0.01, 0.05, 0.02, 0.04, 0.03, 0.001};
    for (int i = 0; i < 7; ++i) {
      const RunClaim c = db.claimRun(experiment, hashOf(i), "{}", i, false);
      db.finishRun(c.run_id, resultJson(i + 1, 0.15, dcm[i], i == 6 ? 1 : 0));  // run 7 fell: not among the best
    }
    db.failRun(db.claimRun(experiment, hashOf(20), "{}", 20, false).run_id, "boom");
  }
  int code = -1;
  const std::string out = captured([&] { return runRunsCommand(path); }, code);
  EXPECT_EQ(code, 0);
  EXPECT_NE(out.find("experiment fig4 (id 1, experiments/fig4.yaml, sha256 " + sha256Hex("name: fig4\n").substr(0, 12)),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("  runs: 8 (done 7, running 0, error 1, interrupted 0, queued 0)\n"), std::string::npos) << out;
  // Only kp varies (step height is the same in every run): it is the one parameter column; the
  // metric at its unit's decimals (m: 6).
  EXPECT_NE(out.find("  best 5 by dcm_error_rms_m among fell = 0:\n"
                     "    run_id  seed  kp  dcm_error_rms_m\n"
                     "    ------  ----  --  ---------------\n"
                     "         2     1   2         0.010000\n"
                     "         4     3   4         0.020000\n"
                     "         6     5   6         0.030000\n"
                     "         5     4   5         0.040000\n"
                     "         3     2   3         0.050000\n"),
            std::string::npos)
      << out;
}

// Not a test of speed (nothing asserted): SQLite's cost per run for the sweep's wall-time budget.
TEST(ResultsDatabase, ReportsClaimPlusFinishTimeOfARealisticRun) {
  TempDir dir;
  ResultsDatabase db = ResultsDatabase::open(dir.file("x.db"));
  const int64_t experiment = db.ensureExperiment(fig4());
  JsonObject params, metrics;
  for (int i = 0; i < 80; ++i) params.add("group" + std::to_string(i / 10) + ".param_" + std::to_string(i), jsonNumber(0.1 * i));
  for (int i = 0; i < 25; ++i) metrics.add("metric_" + std::to_string(i), 0.001 * i);
  metrics.add("fall_reason", "");
  JsonObject result;
  result.add("status", "done").add("params", params).add("metrics", metrics);
  const std::string json = result.str();
  const int runs = 50;
  std::vector<double> ms;
  for (int i = 0; i < runs; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const RunClaim c = db.claimRun(experiment, hashOf(i), json, i, false);
    db.finishRun(c.run_id, json);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::vector<double> rest(ms.begin() + 1, ms.end());
  std::sort(rest.begin(), rest.end());
  std::printf("[ timing   ] claimRun + finishRun, 80 parameters + 26 metrics: first run %.2f ms (creates the view),"
              " then median %.2f ms, max %.2f ms over %d runs\n",
              ms[0], rest[rest.size() / 2], rest.back(), runs - 1);
  const auto start = std::chrono::steady_clock::now();
  const QueryResult all = db.query("SELECT * FROM results");
  std::printf("[ timing   ] SELECT * FROM results (%zu runs x %zu columns): %.2f ms\n", all.rows.size(),
              all.columns.size(), std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  EXPECT_EQ(all.rows.size(), static_cast<size_t>(runs));
  EXPECT_EQ(all.columns.size(), 6u + 80u + 26u);
}


// A tmpfs of `size` mounted on a fresh directory for the test's lifetime; mounted() is false where
// mounting is not allowed (no CAP_SYS_ADMIN), and the test then skips.
class Tmpfs {
 public:
  explicit Tmpfs(const std::string& size) {
    char pattern[] = "/tmp/stairlab-tmpfs-XXXXXX";
    path_ = ::mkdtemp(pattern);
    const std::string options = "size=" + size;
    mounted_ = ::mount("tmpfs", path_.c_str(), "tmpfs", 0, options.c_str()) == 0;
    if (!mounted_) error_ = std::strerror(errno);
  }
  ~Tmpfs() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
    fs::remove_all(path_);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  bool remountReadOnly() {
    return ::mount("tmpfs", path_.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }

 private:
  std::string path_, error_;
  bool mounted_ = false;
};

// Fills the file system holding `path` until a write fails; the filler is `path`.
void fillFileSystem(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::setvbuf(f, nullptr, _IONBF, 0);
  const std::string block(4096, 'x');
  while (std::fwrite(block.data(), 1, block.size(), f) == block.size()) {
  }
  std::fclose(f);
}

// A running row whose pid is alive but belongs to a later process (another start time) is the
// claimer's pid reused: the row is stale and reclaimed; with the right start time it is not.
TEST(ResultsDatabase, ReusedPidIsNotTakenForTheClaimer) {
  TempDir dir;
  const std::string path = dir.file("x.db");
  ResultsDatabase db = ResultsDatabase::open(path);
  const int64_t experiment = db.ensureExperiment(fig4());
  const RunClaim claim = db.claimRun(experiment, hashOf(1), "{}", 1, false);
  Raw raw(path);
  const ProcessIdentity me = processIdentity(::getpid());
  ASSERT_GT(me.start_ticks, 0);
  EXPECT_EQ(raw.scalar("SELECT pid_start FROM runs"), std::to_string(me.start_ticks));
  EXPECT_EQ(raw.scalar("SELECT boot_id FROM runs"), me.boot_id);

  // The same live pid with its true start time: the claimer, skipped.
  EXPECT_EQ(db.claimRun(experiment, hashOf(1), "{}", 1, false).action, RunClaim::Action::kSkip);
  // The same live pid started at another time: a reused pid, reclaimed.
  raw.exec("UPDATE runs SET pid_start = " + std::to_string(me.start_ticks - 1) + " WHERE id = " +
           std::to_string(claim.run_id));
  const RunClaim reused = db.claimRun(experiment, hashOf(1), "{}", 1, false);
  EXPECT_EQ(reused.action, RunClaim::Action::kRun);
  EXPECT_EQ(reused.previous_status, "running");
  EXPECT_EQ(raw.scalar("SELECT pid_start FROM runs"), std::to_string(me.start_ticks));
  // Another boot: the pid means nothing any more.
  raw.exec("UPDATE runs SET boot_id = 'another-boot'");
  EXPECT_EQ(db.claimRun(experiment, hashOf(1), "{}", 1, false).action, RunClaim::Action::kRun);
  // A live child's pid with our start time: its own start time differs, so it is not the claimer.
  const pid_t child = fork();
  if (child == 0) {
    ::pause();
    _exit(0);
  }
  raw.exec("UPDATE runs SET pid = " + std::to_string(child));
  EXPECT_FALSE(claimerAlive(raw.scalar("SELECT host FROM runs"), child, me.start_ticks, me.boot_id));
  EXPECT_TRUE(claimerAlive(raw.scalar("SELECT host FROM runs"), child, processIdentity(child).start_ticks, me.boot_id));
  EXPECT_EQ(db.claimRun(experiment, hashOf(1), "{}", 1, false).action, RunClaim::Action::kRun);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
}

// Every claim stores the code and model provenance beside the run.
TEST(ResultsDatabase, ClaimsCarryTheirProvenance) {
  TempDir dir;
  const std::string path = dir.file("x.db");
  ResultsDatabase db = ResultsDatabase::open(path);
  Provenance p = currentProvenance();
  p.git_commit = "abc123";
  p.git_dirty = 1;
  p.binary_sha256 = sha256Hex("binary");
  db.setProvenance(p);
  const int64_t experiment = db.ensureExperiment(fig4());
  db.claimRun(experiment, hashOf(1), "{}", 1, false, RunAssets{sha256Hex("urdf"), "{\"robot.urdf\": {}}"});
  Raw raw(path);
  EXPECT_EQ(raw.scalar("SELECT git_commit || ' ' || git_dirty || ' ' || binary_sha256 || ' ' || urdf_sha256 || ' ' ||"
                       " assets_json || ' ' || stairlab_version FROM runs"),
            "abc123 1 " + sha256Hex("binary") + " " + sha256Hex("urdf") + " {\"robot.urdf\": {}} " STAIRLAB_VERSION);
  // The run hash covers the model files: another URDF is another run.
  const std::string json = "{\"stabilizer.dcm.kp\": 5}";
  EXPECT_NE(ResultsDatabase::runHash(json, {{"robot.urdf", sha256Hex("a")}}),
            ResultsDatabase::runHash(json, {{"robot.urdf", sha256Hex("b")}}));
  EXPECT_EQ(ResultsDatabase::runHash(json, {{"robot.urdf", sha256Hex("a")}}),
            sha256Hex(json + "\nrobot.urdf sha256=" + sha256Hex("a") + "\n"));
}

// A version-1 file is migrated when opened for writing, refused (with the way out) read-only.
TEST(ResultsDatabase, Version1FileIsMigratedInPlace) {
  TempDir dir;
  const std::string path = dir.file("v1.db");
  {
    Raw raw(path);
    raw.exec(
        "CREATE TABLE experiments (id INTEGER PRIMARY KEY, name TEXT NOT NULL, file_path TEXT NOT NULL, file_content TEXT"
        " NOT NULL, file_hash TEXT NOT NULL, created_at TEXT NOT NULL, git_commit TEXT NOT NULL, git_dirty INTEGER, host TEXT"
        " NOT NULL, stairlab_version TEXT NOT NULL, bullet_version TEXT NOT NULL, compiler TEXT NOT NULL, UNIQUE (name,"
        " file_hash));"
        "CREATE TABLE runs (id INTEGER PRIMARY KEY, experiment_id INTEGER NOT NULL REFERENCES experiments (id), config_hash"
        " TEXT NOT NULL, config_json TEXT NOT NULL, seed INTEGER NOT NULL, status TEXT NOT NULL CHECK (status IN ('queued',"
        " 'running', 'done', 'error', 'interrupted')), error TEXT, started_at TEXT, ended_at TEXT, host TEXT, pid INTEGER,"
        " UNIQUE (experiment_id, config_hash));"
        "CREATE TABLE parameters (run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE, key TEXT NOT NULL,"
        " value_text TEXT NOT NULL, value_real REAL, PRIMARY KEY (run_id, key)) WITHOUT ROWID;"
        "CREATE TABLE metrics (run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE, name TEXT NOT NULL,"
        " value_real REAL, value_text TEXT, PRIMARY KEY (run_id, name)) WITHOUT ROWID;"
        "CREATE TABLE result_columns (position INTEGER PRIMARY KEY, source TEXT NOT NULL CHECK (source IN ('parameter',"
        " 'metric')), key TEXT NOT NULL, column_name TEXT NOT NULL UNIQUE COLLATE NOCASE, UNIQUE (source, key));"
        "CREATE VIEW results AS SELECT r.id AS run_id, e.name AS experiment, r.status AS status, r.seed AS seed,"
        " r.config_hash AS config_hash FROM runs r JOIN experiments e ON e.id = r.experiment_id;"
        "INSERT INTO experiments VALUES (1, 'fig4', 'f.yaml', 'name: fig4', 'h', 't', 'oldcommit', 0, 'host', '0.1.0',"
        " '3.24', 'gcc');"
        "INSERT INTO runs (experiment_id, config_hash, config_json, seed, status, error) VALUES (1, 'x', '{}', 1, 'error',"
        " 'boom');"
        "PRAGMA user_version = 1");
  }
  try {
    ResultsDatabase::openReadOnly(path);
    ADD_FAILURE() << "version 1 opened read-only";
  } catch (const ResultsDatabaseError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": results database schema version 1; run `stairlab sweep` on it once to migrate it to version 2");
  }
  { ResultsDatabase::open(path); }
  Raw raw(path);
  EXPECT_EQ(raw.scalar("PRAGMA user_version"), "2");
  EXPECT_EQ(raw.scalar("SELECT git_commit || ' ' || git_dirty || ' ' || stairlab_version FROM runs"), "oldcommit 0 0.1.0");
  EXPECT_EQ(raw.scalar("SELECT error FROM results"), "boom");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM pragma_table_info('runs') WHERE name IN ('pid_start', 'boot_id', 'binary_sha256',"
                       " 'urdf_sha256', 'assets_json')"),
            "5");
}

TEST(QueryCommands, QueryRefusesWritesAttachAndVacuumInto) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  const std::string before = readBytes(path);
  const std::string copy = dir.file("copy.db");
  for (const std::string& sql : {"VACUUM INTO '" + copy + "'", "ATTACH '" + copy + "' AS other",
                                 std::string("PRAGMA user_version = 9"), std::string("PRAGMA journal_mode = DELETE"),
                                 std::string("SELECT load_extension('x')")}) {
    testing::internal::CaptureStderr();
    int code = -1;
    const std::string out = captured([&] { return runQueryCommand(path, sql, "table"); }, code);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(code, 2) << sql;
    EXPECT_EQ(out, "") << sql;
    EXPECT_NE(err.find("not allowed in a read-only query"), std::string::npos) << sql << ": " << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  EXPECT_FALSE(fs::exists(copy));
  EXPECT_EQ(readBytes(path), before);
  // Reads of any table, and the schema pragmas, stay allowed.
  int code = -1;
  EXPECT_EQ(captured([&] { return runQueryCommand(path, "SELECT COUNT(*) AS n FROM experiments", "csv"); }, code), "n\n1\n");
  EXPECT_EQ(code, 0);
  captured([&] { return runQueryCommand(path, "PRAGMA table_info(results)", "csv"); }, code);
  EXPECT_EQ(code, 0);
}

TEST(QueryCommands, RunawayQueryStopsAtTheTimeLimit) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  const char* forever = "WITH RECURSIVE c(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM c) SELECT max(i) FROM c";
  testing::internal::CaptureStderr();
  int code = -1;
  captured([&] { return runQueryCommand(path, forever, "table", 0.2); }, code);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(code, 2);
  EXPECT_EQ(err, "stairlab: " + path + ": query stopped after 0.2 s (the time limit, --timeout)\n");
  testing::internal::CaptureStderr();
  captured([&] { return runExportCommand(path, dir.file("x.csv"), std::string("kp < (") + forever + ")", 0.2); }, code);
  const std::string export_err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(code, 2);
  EXPECT_NE(export_err.find("query stopped after 0.2 s"), std::string::npos) << export_err;
  EXPECT_FALSE(fs::exists(dir.file("x.csv")));
}

// --csv and --json write each row as it is stepped: the same bytes as the whole result formatted
// at once, for many rows with quoting, NULLs, reals and a blob.
TEST(QueryCommands, StreamedCsvAndJsonEqualTheWholeResultFormatted) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  const std::string sql =
      "WITH RECURSIVE c(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM c LIMIT 20000) SELECT i, 'a,\"b' || i AS t,"
      " i * 0.1 AS r, NULL AS n, x'00ff' AS b FROM c";
  const QueryResult whole = ResultsDatabase::openReadOnly(path).query(sql);
  ASSERT_EQ(whole.rows.size(), 20000u);
  int code = -1;
  EXPECT_EQ(captured([&] { return runQueryCommand(path, sql, "csv"); }, code), formatQueryResult(whole, "csv"));
  EXPECT_EQ(code, 0);
  EXPECT_EQ(captured([&] { return runQueryCommand(path, sql, "json"); }, code), formatQueryResult(whole, "json"));
  EXPECT_EQ(code, 0);
  EXPECT_EQ(captured([&] { return runQueryCommand(path, sql + " LIMIT 0", "json"); }, code), "[]\n");
  EXPECT_EQ(captured([&] { return runQueryCommand(path, sql + " LIMIT 0", "csv"); }, code), "i,t,r,n,b\n");
}

// A text or blob value over 16 MiB is refused before it is read, naming its column and row; a
// value over 64 MiB is refused while SQLite builds it (zeroblob(1e9) is never materialised).
TEST(QueryCommands, AValueOverTheCapIsAOneLineErrorNamingItsColumn) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  for (const std::string format : {"table", "csv", "json"}) {
    SCOPED_TRACE(format);
    int code = -1;
    testing::internal::CaptureStderr();
    const std::string out = captured(
        [&] { return runQueryCommand(path, "SELECT 1 AS small, zeroblob(20000000) AS big UNION ALL SELECT 2, 'x'", format); },
        code);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(code, 2);
    EXPECT_EQ(err, "stairlab: " + path +
                       ": column 'big' of row 1 holds 20000000 bytes, more than the 16 MiB a query prints (select substr() or "
                       "length() of it)\n");
    EXPECT_LT(out.size(), 100u);
    testing::internal::CaptureStderr();
    captured([&] { return runQueryCommand(path, "SELECT zeroblob(1e9) AS huge", format); }, code);
    EXPECT_EQ(testing::internal::GetCapturedStderr(),
              "stairlab: " + path +
                  ": the query builds a value over 64 MiB (the limit of a value inside a query; one printed holds at most "
                  "16 MiB)\n");
    EXPECT_EQ(code, 2);
  }
  // A row holds at most 64 MiB of text and blobs: five values of 15 MB each are refused.
  int code = -1;
  testing::internal::CaptureStderr();
  captured([&] {
    return runQueryCommand(path, "SELECT zeroblob(15000000) AS a, zeroblob(15000000) AS b, zeroblob(15000000) AS c,"
                                 " zeroblob(15000000) AS d, zeroblob(15000000) AS e", "csv");
  }, code);
  EXPECT_EQ(testing::internal::GetCapturedStderr(),
            "stairlab: " + path + ": row 1 holds more than 64 MiB of text and blobs, the most a query prints in one row\n");
  EXPECT_EQ(code, 2);
  // SQLite's heap is limited during the command only (512 MiB), the caller's limit restored.
  const sqlite3_int64 heap_limit = sqlite3_hard_heap_limit64(-1);
  // Up to the cap a value prints whole.
  EXPECT_EQ(captured([&] { return runQueryCommand(path, "SELECT length(CAST(zeroblob(16777216) AS BLOB)) AS n", "csv"); }, code),
            "n\n16777216\n");
  EXPECT_EQ(captured([&] { return runQueryCommand(path, "SELECT zeroblob(16777216) AS b", "csv"); }, code).size(),
            2u + 16777216u + 1u);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(sqlite3_hard_heap_limit64(-1), heap_limit);
}

// The heap limit lowers SQLite's limit for its scope only, keeps a lower one already set, and
// nests (the fuzz target holds 256 MiB for the process while `query` would hold 512 MiB).
TEST(QueryCommands, SqliteHeapLimitLowersForItsScopeAndKeepsALowerOne) {
  const sqlite3_int64 before = sqlite3_hard_heap_limit64(-1);
  {
    const SqliteHeapLimit outer(size_t{256} << 20);
    EXPECT_EQ(sqlite3_hard_heap_limit64(-1), sqlite3_int64{256} << 20);
    {
      const SqliteHeapLimit inner(kMaxQuerySqliteHeapBytes);  // higher: the lower one stays
      EXPECT_EQ(sqlite3_hard_heap_limit64(-1), sqlite3_int64{256} << 20);
      const SqliteHeapLimit lower(size_t{64} << 20);
      EXPECT_EQ(sqlite3_hard_heap_limit64(-1), sqlite3_int64{64} << 20);
    }
    EXPECT_EQ(sqlite3_hard_heap_limit64(-1), sqlite3_int64{256} << 20);
  }
  EXPECT_EQ(sqlite3_hard_heap_limit64(-1), before);
}

// The aligned table holds its rows to size the columns, up to 128 MiB (one wide value pads every
// row of its column); beyond, one line suggesting --csv, which streams the same rows.
TEST(QueryCommands, ATableOverItsCapSuggestsCsv) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  const std::string sql =
      "WITH RECURSIVE c(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM c LIMIT 200)"
      " SELECT CASE WHEN i = 1 THEN printf('%.*c', 1000000, 'x') ELSE 'y' END AS t FROM c";
  int code = -1;
  testing::internal::CaptureStderr();
  EXPECT_EQ(captured([&] { return runQueryCommand(path, sql, "table"); }, code), "");
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(code, 2);
  EXPECT_EQ(err.rfind("stairlab: " + path + ": the result is over 128 MiB as an aligned table (at least ", 0), 0u) << err;
  EXPECT_NE(err.find(" MiB): use --csv or --json, which stream it\n"), std::string::npos) << err;
  EXPECT_EQ(captured([&] { return runQueryCommand(path, sql, "csv"); }, code).size(), 2u + 1000001u + 199u * 2u);
  EXPECT_EQ(code, 0);
}

// --timeout covers the writing of the rows: with stdout a pipe nobody reads, a 1 MB value fills it
// and the query stops at the limit instead of waiting for the reader.
TEST(QueryCommands, TheTimeLimitCoversWritingTheRows) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  for (const std::string format : {"table", "csv", "json"}) {
    SCOPED_TRACE(format);
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    std::fflush(stdout);
    const int saved = dup(STDOUT_FILENO);
    dup2(fds[1], STDOUT_FILENO);
    testing::internal::CaptureStderr();
    const int code = runQueryCommand(path, "SELECT zeroblob(1000000) AS b", format, 0.3);
    const std::string err = testing::internal::GetCapturedStderr();
    dup2(saved, STDOUT_FILENO);
    close(saved);
    close(fds[0]);
    close(fds[1]);
    EXPECT_EQ(code, 2);
    EXPECT_EQ(err, "stairlab: " + path + ": query stopped after 0.3 s (the time limit, --timeout)\n");
  }
}

// `--where` is a condition over the results view and can read nothing else.
TEST(QueryCommands, ExportWhereCannotReadOutsideTheResultsView) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  const std::string csv = dir.file("out.csv");
  for (const std::string& where :
       {std::string("1=1) UNION SELECT id, name, file_content, 1, 2, 3, 4, 5, 6, 7, 8 FROM experiments --"),
        std::string("kp IN (SELECT value_real FROM parameters)"), std::string("(SELECT file_content FROM experiments) IS NOT NULL"),
        std::string("1=1); DELETE FROM runs; --")}) {
    testing::internal::CaptureStderr();
    int code = -1;
    captured([&] { return runExportCommand(path, csv, where); }, code);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(code, 2) << where;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_EQ(err.find("name: fig4"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(csv)) << where;
  }
  testing::internal::CaptureStderr();
  int code = -1;
  captured([&] { return runExportCommand(path, csv, "1=1) UNION SELECT id, name, file_content FROM experiments --"); }, code);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("not allowed in a condition on the results view: reading table experiments"),
            std::string::npos);
  Raw raw(path);
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM runs"), "2");
  // A subquery over the results view itself is a condition like any other.
  captured([&] { return runExportCommand(path, csv, "kp = (SELECT max(kp) FROM results)"); }, code);
  EXPECT_EQ(code, 0);
  const std::string text = readBytes(csv);
  EXPECT_NE(text.find("\n2,fig4,done,"), std::string::npos) << text;
  EXPECT_EQ(text.find("\n1,fig4,done,"), std::string::npos) << text;
}

TEST(QueryCommands, ExportRefusesTheDatabaseAndAnySqliteFile) {
  TempDir dir;
  const std::string path = knownDatabase(dir);
  { Raw other(dir.file("other.db")); other.exec("CREATE TABLE t (x); INSERT INTO t VALUES (1)"); }
  const std::string other_before = readBytes(dir.file("other.db"));
  const std::string before = readBytes(path);
  fs::create_directories(dir.file("sub"));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {path, "is the database itself"},
      {dir.file("sub/../known.db"), "is the database itself"},
      {path + "-wal", "is the database's wal file"},
      {dir.file("other.db"), "is an SQLite file; refusing to overwrite it"},
      {dir.file("sub"), "is a directory"}};
  for (const auto& [target, message] : cases) {
    testing::internal::CaptureStderr();
    int code = -1;
    captured([&] { return runExportCommand(path, target, ""); }, code);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(code, 2) << target;
    EXPECT_EQ(err, "stairlab: export --csv " + target + ": " + message + (message == "is a directory" ? ", expected a file" : message.find("itself") != std::string::npos || message.find("wal") != std::string::npos ? "; give a .csv file" : "") + "\n");
  }
  EXPECT_EQ(readBytes(path), before);
  EXPECT_EQ(readBytes(dir.file("other.db")), other_before);
  // Nothing but the files made above: no temporary left behind.
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir.file(""))) names.insert(entry.path().filename().string());
  for (const std::string& name : names) EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
}

// On a read-only file system (no -shm can be made), query, export and runs still read the file.
TEST(QueryCommands, ReadOnlyFileSystemCanStillBeQueried) {
  Tmpfs tmpfs("4m");
  if (!tmpfs.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (" << tmpfs.error() << ")";
  const std::string path = tmpfs.file("ro.db");
  {
    ResultsDatabase db = ResultsDatabase::open(path);
    const int64_t experiment = db.ensureExperiment(fig4());
    const RunClaim a = db.claimRun(experiment, hashOf(1), "{}", 1, false);
    db.finishRun(a.run_id, resultJson(5.0, 0.15, 0.01, 0));
  }
  ASSERT_FALSE(fs::exists(path + "-wal"));  // checkpointed and removed at close
  if (!tmpfs.remountReadOnly()) GTEST_SKIP() << "cannot remount the tmpfs read-only (" << std::strerror(errno) << ")";
  int code = -1;
  EXPECT_EQ(captured([&] { return runQueryCommand(path, "SELECT kp FROM results", "csv"); }, code), "kp\n5\n");
  EXPECT_EQ(code, 0);
  TempDir out;
  captured([&] { return runExportCommand(path, out.file("r.csv"), "fell = 0"); }, code);
  EXPECT_EQ(code, 0);
  EXPECT_NE(readBytes(out.file("r.csv")).find(",5,"), std::string::npos);
  const std::string runs = captured([&] { return runRunsCommand(path); }, code);
  EXPECT_EQ(code, 0);
  EXPECT_NE(runs.find("runs: 1 (done 1"), std::string::npos) << runs;
}

// A full disk is a storage failure, not bad input; the reserve gives back room for the last marks.
TEST(ResultsDatabase, DiskFullIsAStorageFailure) {
  Tmpfs tmpfs("1m");
  if (!tmpfs.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (" << tmpfs.error() << ")";
  const std::string path = tmpfs.file("full.db");
  ResultsDatabase db = ResultsDatabase::open(path);
  const int64_t experiment = db.ensureExperiment(fig4());
  const RunClaim a = db.claimRun(experiment, hashOf(1), "{}", 1, false);
  fillFileSystem(tmpfs.file("filler"));
  JsonObject params, metrics;
  for (int i = 0; i < 400; ++i) params.add("group.param_" + std::to_string(i), std::string(100, 'v'));
  metrics.add("fell", 0);
  JsonObject result;
  result.add("status", "done").add("params", params).add("metrics", metrics);
  try {
    db.finishRun(a.run_id, result.str());
    ADD_FAILURE() << "finishRun succeeded on a full file system";
  } catch (const ResultsDatabaseError& e) {
    EXPECT_TRUE(e.storageFailed()) << e.what();
  }
  // Export onto the full file system fails with its temporary file removed.
  int code = -1;
  testing::internal::CaptureStderr();
  captured([&] { return runExportCommand(path, tmpfs.file("r.csv"), ""); }, code);
  testing::internal::GetCapturedStderr();
  EXPECT_NE(code, 0);
  for (const auto& entry : fs::directory_iterator(tmpfs.file("")))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  fs::remove(tmpfs.file("filler"));
  db.interruptRuns({a.run_id});
  EXPECT_EQ(db.query("SELECT status FROM runs").rows.at(0).at(0).text, "interrupted");
}

TEST(QueryCommands, RunsShowsAxesFallsErrorsStaleRowsAndProvenance) {
  TempDir dir;
  const std::string path = dir.file("x.db");
  {
    ResultsDatabase db = ResultsDatabase::open(path);
    Provenance p = currentProvenance();
    p.git_commit = "1111111111111111";
    p.binary_sha256 = sha256Hex("one");
    db.setProvenance(p);
    const int64_t experiment = db.ensureExperiment(fig4());
    for (int i = 0; i < 4; ++i) {
      const RunClaim c = db.claimRun(experiment, hashOf(i), "{}", i, false, RunAssets{sha256Hex("urdf"), "{}"});
      db.finishRun(c.run_id, resultJson(i < 2 ? 4 : 5, 0.15, 0.01 * (i + 1), i == 3 ? 1 : 0));
    }
    p.git_commit = "2222222222222222";
    db.setProvenance(p);
    db.failRun(db.claimRun(experiment, hashOf(10), "{}", 10, false).run_id, "timeout: no result within 1 s (--run-timeout)");
    db.failRun(db.claimRun(experiment, hashOf(11), "{}", 11, false).run_id, "timeout: no result within 1 s (--run-timeout)");
    db.failRun(db.claimRun(experiment, hashOf(12), "{}", 12, false).run_id, "stairlab: boom");
    db.claimRun(experiment, hashOf(13), "{}", 13, false);
  }
  {
    const pid_t child = fork();
    if (child == 0) _exit(0);
    waitpid(child, nullptr, 0);
    Raw raw(path);
    raw.exec("UPDATE runs SET pid = " + std::to_string(child) + " WHERE status = 'running'");
  }
  int code = -1;
  const std::string out = captured([&] { return runRunsCommand(path); }, code);
  EXPECT_EQ(code, 0);
  EXPECT_NE(out.find("  runs: 8 (done 4, running 1, error 3, interrupted 0, queued 0)\n"), std::string::npos) << out;
  EXPECT_NE(out.find("  axes (done runs, fell per value):\n    stabilizer.dcm.kp: 4 (2 done, 0 fell), 5 (2 done, 1 fell)\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("  errors:\n    2 x timeout: no result within 1 s (--run-timeout)\n    1 x stairlab: boom\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("  stale running rows (their process is gone; the next sweep runs them again): 1\n    run 8 (pid "),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("  provenance differs across runs (2 groups):\n    4 runs: git 111111111111"), std::string::npos) << out;
  EXPECT_NE(out.find("    4 runs: git 222222222222"), std::string::npos) << out;
}

}  // namespace
}  // namespace stairlab
