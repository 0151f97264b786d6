// The results database of `stairlab sweep`: one SQLite file holding every experiment file, every
// run's resolved config with the provenance of the code and model files that ran it, and each
// run's parameters and metrics, so sweeps resume, never run a point twice, and are queried with
// plain SQL (`sqlite3 results/x.db "SELECT ... FROM results"`).
//
// Schema version 2 (PRAGMA user_version = 2; WAL journal; foreign keys on). Times are UTC
// ISO-8601 with milliseconds ("2025-01-31T12:00:00.123Z"). A version-1 file is migrated in place
// when opened for writing (new run columns NULL, provenance copied from its experiment row); read
// only, it is refused with a line saying so.
//
//   experiments  one row per distinct experiment file (name, content hash)
//     id INTEGER PRIMARY KEY, name TEXT, file_path TEXT (as given), file_content TEXT (the YAML),
//     file_hash TEXT (SHA-256 hex of file_content), created_at TEXT (first sweep),
//     git_commit, git_dirty, host, stairlab_version, bullet_version ("3.24"), compiler
//     (__VERSION__): the first sweep's, kept for reference; the runs carry their own;
//     UNIQUE(name, file_hash)
//   runs         one row per (experiment, resolved config)
//     id INTEGER PRIMARY KEY, experiment_id INTEGER REFERENCES experiments,
//     config_hash TEXT, config_json TEXT (every leaf, flat JSON, repository root stripped),
//     seed INTEGER, status TEXT CHECK IN ('queued', 'running', 'done', 'error', 'interrupted'),
//     error TEXT (one line, status error; "timeout: ..." when --run-timeout stopped it),
//     started_at TEXT, ended_at TEXT,
//     host TEXT, pid INTEGER, pid_start INTEGER (start time of that process in clock ticks since
//     boot, /proc/PID/stat field 22), boot_id TEXT (/proc/sys/kernel/random/boot_id): the
//     process that claimed it, so a reused pid is not taken for the claimer;
//     git_commit TEXT ('unknown' outside a checkout), git_dirty INTEGER (1, 0, NULL = unknown),
//     stairlab_version TEXT, binary_sha256 TEXT (the stairlab binary that ran it),
//     urdf_sha256 TEXT, assets_json TEXT ({"robot.urdf": {"path", "sha256"}, "robot.half_sitting":
//     ..., "scene.file": ...}: every file the run read); UNIQUE(experiment_id, config_hash)
//     config_hash = SHA-256 of config_json, a newline, then "KEY sha256=HEX" lines for
//     robot.urdf and robot.half_sitting: the model's contents are part of the experiment, so a
//     changed URDF gives new runs, never the old results. The scene file's keys are all in
//     config_json; its hash is provenance only. Runs of a version-1 file have hashes of
//     config_json alone, so a resume runs them again under the new hash.
//   parameters   one row per run and dotted config key (written when the run is done)
//     run_id INTEGER REFERENCES runs, key TEXT ("stabilizer.dcm.kp"), value_text TEXT (as
//     `stairlab run` printed it), value_real REAL (the number; NULL when not numeric);
//     PRIMARY KEY(run_id, key)
//   metrics      one row per run and metric (written when the run is done)
//     run_id INTEGER REFERENCES runs, name TEXT ("dcm_error_rms_m"), value_real REAL (numbers),
//     value_text TEXT (strings such as fall_reason); PRIMARY KEY(run_id, name)
//   result_columns  the results view's columns, one per parameter key and metric name ever seen
//     source TEXT ('parameter' | 'metric'), key TEXT, column_name TEXT UNIQUE COLLATE NOCASE;
//     PRIMARY KEY(source, key)
//   tunings      one row per `stairlab tune` tuning (runner/store/TuningStore.h), created on the
//                first tuning (a database without the two tuning tables is a valid version-2 file)
//     id INTEGER PRIMARY KEY, experiment TEXT (name), spec_hash TEXT UNIQUE (SHA-256 of the spec
//     without its budget, the resolved base config and the model files), algorithm TEXT,
//     objective TEXT ("mean dcm_error_rms_m over ..."), variables_json TEXT ([{"key", "low",
//     "high", "log"}, ...]), status TEXT ('running', 'done', 'interrupted', 'failed'),
//     best_evaluation INTEGER (an idx of tune_evaluations)
//   tune_evaluations  one row per objective evaluation of a tuning
//     tuning_id INTEGER (tunings.id), idx INTEGER (from 0, in NLopt's order), params_json TEXT
//     ({"stabilizer.dcm.kp": 5, ...}), objective REAL, falls INTEGER, runs INTEGER;
//     PRIMARY KEY(tuning_id, idx). Its runs are ordinary rows of `runs`, found by config hash.
//   results      VIEW, one row per run: run_id, experiment (name), status, seed, config_hash, error,
//     then one typed column per parameter and per metric, named by the key's last component (kp,
//     step_height_m, dcm_error_rms_m, fell, ...): REAL when numeric, else TEXT, NULL when absent.
//     A name already taken (by a fixed column or an earlier key) gets its parent group as prefix
//     ("simulation.seed" -> simulation_seed; a metric clashing with a parameter -> metrics_NAME);
//     a column keeps its name once given. Recreated inside finishRun when a new key appears.
//
// Concurrency: several processes (even several sweeps) may share one file. Each write is one
// BEGIN IMMEDIATE transaction (busy timeout 30 s, then retried), so a run is either done with all
// its parameters and metrics or not done at all. synchronous = NORMAL (WAL's usual setting): a
// killed process loses nothing committed; a power cut may lose the last commits, never half of
// one. Open one ResultsDatabase per process; never use an open one across fork().
// Reading: the query commands open the file read-only; on a read-only file system (no -shm can be
// made) they fall back to SQLite's immutable mode, which reads the main file only. A read-only
// connection cannot remove the -wal and -shm files SQLite makes beside a WAL file, so when they
// were not there before it opened and the -wal is still empty, closing it lets a brief read-write
// connection that only reads the schema remove them if it is the file's last connection, as
// SQLite does at any close (an empty -wal: nothing to checkpoint into the file).
// Every file is opened through a URI (sqliteFileUri), so a path is never taken for one.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "runner/common/Sha256.h"

struct sqlite3;

namespace stairlab {

// An experiment file as a sweep read it. file_hash empty: computed from file_content.
struct ExperimentInfo {
  std::string name;
  std::string file_path;
  std::string file_content;
  std::string file_hash;
};

// Where and with what the results were produced; recorded with each new experiment row and,
// with the binary's hash, with every claimed run.
struct Provenance {
  std::string git_commit = "unknown";  // `git rev-parse HEAD` in dataRoot(), else builtCommit()
  int git_dirty = -1;                  // 1 dirty, 0 clean, -1 unknown (stored as NULL)
  std::string host;
  std::string stairlab_version;
  std::string bullet_version;
  std::string compiler;
  std::string binary_sha256;           // of the executable that runs the children; empty = unknown
};
// The checkout's and this build's provenance; binary_sha256 of `executable` when not empty.
Provenance currentProvenance(const std::string& executable = "");

// The model and asset files one run reads, as stored with its claim.
struct RunAssets {
  std::string urdf_sha256;
  std::string assets_json;  // {"robot.urdf": {"path": ..., "sha256": ...}, ...}
};

// What identifies a live process beyond its pid: its start time and the boot it belongs to.
struct ProcessIdentity {
  int64_t pid = 0;
  int64_t start_ticks = -1;  // /proc/PID/stat field 22; -1 when unreadable
  std::string boot_id;
};
ProcessIdentity processIdentity(int64_t pid);
// True when `claimer` (host, pid, start time, boot) is still the process running on this host.
// A dead pid, a pid reused by a later process (other start time) or another boot: false.
bool claimerAlive(const std::string& host, int64_t pid, int64_t start_ticks, const std::string& boot_id);

struct RunClaim {
  enum class Action { kRun, kSkip };
  int64_t run_id = 0;
  Action action = Action::kSkip;
  // The status found before the claim: "" (new row), "done", "running" (by a live process, or
  // reclaimed from a dead one), "error", "interrupted" or "queued".
  std::string previous_status;
};

// One value of a query result, with SQLite's storage class.
struct QueryCell {
  enum class Type { kNull, kInteger, kReal, kText, kBlob };
  Type type = Type::kNull;
  std::string text;  // integer in decimal, real as the shortest text that round-trips, text as is
};

struct QueryResult {
  std::vector<std::string> columns;
  std::vector<std::vector<QueryCell>> rows;
};

// Thrown for a database that cannot be opened or used (wrong file, wrong version, SQL error);
// what() is one line naming the file. storageFailed(): the file system refused (full, I/O error,
// read-only) or memory ran out, as opposed to bad input.
class ResultsDatabaseError : public std::runtime_error {
 public:
  explicit ResultsDatabaseError(const std::string& message, int sqlite_code = 0)
      : std::runtime_error(message), sqlite_code_(sqlite_code) {}
  // An SQL text SQLite refused: its own message and the byte of the text it points at (-1: none).
  ResultsDatabaseError(const std::string& message, int sqlite_code, std::string sql_message, int sql_offset)
      : std::runtime_error(message), sqlite_code_(sqlite_code), sql_message_(std::move(sql_message)), sql_offset_(sql_offset) {}
  int sqliteCode() const { return sqlite_code_; }
  bool storageFailed() const;
  const std::string& sqlMessage() const { return sql_message_; }
  int sqlOffset() const { return sql_offset_; }

 private:
  int sqlite_code_;
  std::string sql_message_;
  int sql_offset_ = -1;
};

// Which statements `query` accepts. kInternal: any (the commands' own SQL). kReadOnly: reads of
// any table, no ATTACH, VACUUM or writes (`stairlab query`). kResultsView: reads of the results
// view only (`stairlab export --where`).
enum class QueryScope { kInternal, kReadOnly, kResultsView };

// The wall-clock limit of a query of the query commands, over its steps and what is done with its
// rows (writing them out): check() throws ResultsDatabaseError "PATH: query stopped after S s (the
// time limit, --timeout)" once it has passed. timeout_s <= 0: no limit.
class QueryDeadline {
 public:
  QueryDeadline(std::string path, double timeout_s);
  bool limited() const { return timeout_s_ > 0.0; }
  bool passed() const { return limited() && std::chrono::steady_clock::now() > at_; }
  std::chrono::steady_clock::time_point at() const { return at_; }
  void check() const;
  [[noreturn]] void fail() const;

 private:
  std::string path_;
  double timeout_s_;
  std::chrono::steady_clock::time_point at_;
};

// What forEachRow lets one statement take. With max_value_bytes > 0, a row's text and blob values
// together and a value the statement builds inside SQLite (SQLite's length limit,
// SQLITE_LIMIT_LENGTH, for the call) are held to kLengthFactor times max_value_bytes.
struct QueryLimits {
  const QueryDeadline* deadline = nullptr;  // checked by SQLite's progress handler and between rows
  size_t max_value_bytes = 0;               // > 0: a longer text or blob value is refused, naming its column
  static constexpr size_t kLengthFactor = 4;
};

// A table of the schema above, as SQLite reports it from the schema's own SQL: its name and
// columns, and whether a valid database may lack it (the tuning tables).
struct SchemaTable {
  std::string name;
  std::vector<std::string> columns;
  bool optional = false;
};

class ResultsDatabase {
 public:
  // Every table of the schema, in creation order (the list `stairlab merge` merges, and checks
  // shards against); derived once from the schema SQL in an in-memory database.
  static const std::vector<SchemaTable>& schemaTables();

  // Opens `path` for reading and writing, creating the file and schema v2 when it does not exist
  // (or is empty). Throws ResultsDatabaseError, leaving the file untouched, when the parent
  // directory is missing, the file is not SQLite, not a stairlab database (another user_version,
  // or tables without the schema's columns), or of another version.
  static ResultsDatabase open(const std::string& path);
  // Opens an existing stairlab database read-only (the query commands); same checks. On a file
  // system where SQLite cannot create the -shm file, opens it immutable.
  static ResultsDatabase openReadOnly(const std::string& path);
  // The checks a command makes before it writes to `path`, without writing to it: an existing,
  // non-empty file must be a stairlab database of version 2 (or 1, which open() migrates) whose
  // tables have the schema's columns and that passes SQLite's PRAGMA quick_check. Absent or
  // empty: nothing to check (open() creates it). Throws ResultsDatabaseError naming the file.
  static void checkBeforeWriting(const std::string& path);

  // PRAGMA quick_check (pages, cells, record formats; not index contents): throws
  // ResultsDatabaseError ("PATH: fails SQLite's integrity check (...)") unless it says ok.
  void checkIntegrity();
  // The tunings and tune_evaluations tables, created (both in one transaction) if absent.
  void ensureTuningTables();

  ResultsDatabase(ResultsDatabase&& other) noexcept;
  ResultsDatabase& operator=(ResultsDatabase&& other) noexcept;
  ResultsDatabase(const ResultsDatabase&) = delete;
  ResultsDatabase& operator=(const ResultsDatabase&) = delete;
  ~ResultsDatabase();

  const std::string& path() const { return path_; }

  // The experiment row for (name, file hash), inserted with the current provenance if absent.
  int64_t ensureExperiment(const ExperimentInfo& info);

  // The provenance stored with every later claim (default: currentProvenance() at the first).
  void setProvenance(const Provenance& provenance);
  const Provenance& provenance() const { return provenance_; }

  // In one transaction: no row -> insert as running by this process (host, pid, start time, boot)
  // with the provenance and `assets` (kRun); done -> kSkip; running by a claimer that is no longer
  // alive on this host (claimerAlive), interrupted or queued -> reclaim (kRun); running by a live
  // process or another host -> kSkip; error -> kRun if retry_failed, else kSkip.
  RunClaim claimRun(int64_t experiment, const std::string& config_hash, const std::string& config_json,
                    unsigned seed, bool retry_failed, const RunAssets& assets = {});
  // In one transaction: the parameters ("params": {dotted key: text}) and metrics ("metrics":
  // {name: number|string}) of `stairlab run --json` output, status done, ended_at. Throws (and
  // writes nothing) when the JSON is malformed or the run is not running.
  void finishRun(int64_t run, const std::string& result_json);
  // Status error with a one-line message, or interrupted; ended_at set. No parameters or metrics.
  void failRun(int64_t run, const std::string& error);
  void interruptRun(int64_t run);
  // All of `runs` interrupted in one transaction (a storage failure's last write).
  void interruptRuns(const std::vector<int64_t>& runs);

  // Gives new parameter keys and metric names their results-view columns, as finishRun does, and
  // recreates the view when any is new; for `stairlab merge`, inside the transaction it opened.
  void addResultColumns(const std::vector<std::string>& parameter_keys, const std::vector<std::string>& metric_names) {
    updateResultColumns(parameter_keys, metric_names);
  }

  // Number of runs of `experiment` in each status; every status is present (0 when none).
  std::map<std::string, int> statusCounts(int64_t experiment);

  // Runs one SQL statement and returns its columns and rows. Outside kInternal, a statement the
  // scope forbids is refused ("not allowed in ...: ..."), and one running longer than timeout_s
  // (> 0) is stopped ("query stopped after S s").
  QueryResult query(const std::string& sql, QueryScope scope = QueryScope::kInternal, double timeout_s = 0.0);
  // The same statement checks, then each row handed to on_row as it is stepped, nothing of the
  // result kept: on_columns once with the column names, on_row per row (it may move the cells out;
  // they are refilled for the next row). The deadline is checked by SQLite every 10000 virtual
  // machine steps and after each on_row; a text or blob over max_value_bytes is refused before it
  // is read ("PATH: column 'C' of row N holds B bytes, more than the M MiB ..."), so is a row whose
  // values hold more than kLengthFactor times that ("PATH: row N holds more than ..."), and a value
  // built over that is refused by SQLite ("PATH: the query builds a value over ...").
  void forEachRow(const std::string& sql, QueryScope scope, const QueryLimits& limits,
                  const std::function<void(const std::vector<std::string>& columns)>& on_columns,
                  const std::function<void(std::vector<QueryCell>& row)>& on_row);

  // SHA-256 (hex) of the config JSON with every "<dataRoot()>/" prefix removed, so the same
  // config hashes alike in any checkout or installation.
  static std::string configHash(const std::string& config_json);
  // configHash of config_json followed by one "KEY sha256=HEX" line per model file (see above).
  static std::string runHash(const std::string& config_json,
                             const std::vector<std::pair<std::string, std::string>>& model_hashes);

 private:
  ResultsDatabase(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  static ResultsDatabase openChecked(const std::string& path, bool read_only, bool immutable, bool checking = false);
  // Read-only, immutable where no -shm can be made. checking: also what open() accepts and
  // changes (version 1, an empty database), for checkBeforeWriting.
  static ResultsDatabase openForReading(const std::string& path, bool checking);
  // Throws unless every table of the schema (but the optional ones) is there with its columns;
  // version 1: the runs table without the columns version 2 added.
  void checkSchemaTables(int64_t version);
  void close();
  void migrateFromVersion1();
  void exec(const std::string& sql);
  // exec() retried while another connection holds a lock the busy handler cannot wait for (a
  // journal-mode change, a read snapshot racing a schema creation).
  void execRetryingWhileBusy(const std::string& sql);
  void beginImmediate();
  void updateResultColumns(const std::vector<std::string>& parameter_keys, const std::vector<std::string>& metric_names);

  sqlite3* db_ = nullptr;
  std::string path_;
  bool remove_wal_files_ = false;  // read-only, and no -wal or -shm beside the file at open
  bool provenance_set_ = false;
  Provenance provenance_;
};

// The URI of the file at `path` (absolute, '%', '?' and '#' escaped) with `query` ("mode=ro")
// appended when not empty: how every connection and ATTACH names a file.
std::string sqliteFileUri(const std::string& path, const std::string& query = "");

// `text` as an SQL string literal ('it''s') and as a quoted identifier ("col""name").
std::string sqlStringLiteral(const std::string& text);
std::string sqlIdentifier(const std::string& text);

}  // namespace stairlab
