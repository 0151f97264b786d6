#include "runner/store/ResultsDatabase.h"
#include "runner/common/DataRoot.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <sstream>
#include <set>
#include <thread>

#include <signal.h>
#include <unistd.h>

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include "runner/common/JoinWords.h"
#include "runner/common/Json.h"

#ifndef STAIRLAB_VERSION
#define STAIRLAB_VERSION "unknown"
#endif

namespace stairlab {
namespace {

constexpr int kSchemaVersion = 2;
constexpr int kBusyTimeoutMs = 30000;
constexpr int kBeginAttempts = 20;  // after each busy timeout: up to 10 minutes in all

constexpr const char* kSchema = R"sql(
CREATE TABLE experiments (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  file_path TEXT NOT NULL,
  file_content TEXT NOT NULL,
  file_hash TEXT NOT NULL,
  created_at TEXT NOT NULL,
  git_commit TEXT NOT NULL,
  git_dirty INTEGER,
  host TEXT NOT NULL,
  stairlab_version TEXT NOT NULL,
  bullet_version TEXT NOT NULL,
  compiler TEXT NOT NULL,
  UNIQUE (name, file_hash));
CREATE TABLE runs (
  id INTEGER PRIMARY KEY,
  experiment_id INTEGER NOT NULL REFERENCES experiments (id),
  config_hash TEXT NOT NULL,
  config_json TEXT NOT NULL,
  seed INTEGER NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('queued', 'running', 'done', 'error', 'interrupted')),
  error TEXT,
  started_at TEXT,
  ended_at TEXT,
  host TEXT,
  pid INTEGER,
  pid_start INTEGER,
  boot_id TEXT,
  git_commit TEXT,
  git_dirty INTEGER,
  stairlab_version TEXT,
  binary_sha256 TEXT,
  urdf_sha256 TEXT,
  assets_json TEXT,
  UNIQUE (experiment_id, config_hash));
CREATE TABLE parameters (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  key TEXT NOT NULL,
  value_text TEXT NOT NULL,
  value_real REAL,
  PRIMARY KEY (run_id, key)) WITHOUT ROWID;
CREATE TABLE metrics (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  value_real REAL,
  value_text TEXT,
  PRIMARY KEY (run_id, name)) WITHOUT ROWID;
CREATE TABLE result_columns (
  position INTEGER PRIMARY KEY,
  source TEXT NOT NULL CHECK (source IN ('parameter', 'metric')),
  key TEXT NOT NULL,
  column_name TEXT NOT NULL UNIQUE COLLATE NOCASE,
  UNIQUE (source, key));
)sql";

// The tables `stairlab tune` adds on its first tuning (schemaTables(): optional).
constexpr const char* kTuningSchema = R"sql(
CREATE TABLE IF NOT EXISTS tunings (
  id INTEGER PRIMARY KEY,
  experiment TEXT,
  spec_hash TEXT UNIQUE,
  algorithm TEXT,
  objective TEXT,
  variables_json TEXT,
  status TEXT,
  best_evaluation INTEGER);
CREATE TABLE IF NOT EXISTS tune_evaluations (
  tuning_id INTEGER,
  idx INTEGER,
  params_json TEXT,
  objective REAL,
  falls INTEGER,
  runs INTEGER,
  PRIMARY KEY (tuning_id, idx));
)sql";

// Columns a version-1 runs table lacks, with their types.
constexpr const char* kVersion2RunColumns[][2] = {
    {"pid_start", "INTEGER"}, {"boot_id", "TEXT"}, {"git_commit", "TEXT"}, {"git_dirty", "INTEGER"},
    {"stairlab_version", "TEXT"}, {"binary_sha256", "TEXT"}, {"urdf_sha256", "TEXT"}, {"assets_json", "TEXT"}};

constexpr const char* kFixedColumns[] = {"run_id", "experiment", "status", "seed", "config_hash", "error"};

std::string utcNow() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const long millis =
      static_cast<long>(std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buffer[40];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%S", &utc);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03ldZ", buffer, millis);
  return out;
}

std::string hostName() {
  char buffer[256] = {};
  if (gethostname(buffer, sizeof buffer - 1) != 0) return "unknown";
  return buffer;
}

bool processAlive(int64_t pid) {
  if (pid <= 0) return false;
  return kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH;
}

// Runs `body` inside BEGIN IMMEDIATE ... COMMIT; rolls back on any exception.
template <class F>
auto inTransaction(sqlite3* db, F&& body) {
  try {
    auto result = body();
    return result;
  } catch (...) {
    sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::string firstLineOf(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

// Output of a shell command and whether it exited with status 0.
bool runCommand(const std::string& command, std::string& output) {
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return false;
  output.clear();
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) output.append(buffer.data(), n);
  return pclose(pipe) == 0;
}

std::string shellQuote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// A whole-text finite number ("5", "-0.25", "1e-3"); not "nan", "inf", "", " 5" or "[1, 2]".
bool parseNumber(const std::string& text, double& value) {
  if (text.empty()) return false;
  const char first = text[0];
  if (!(std::isdigit(static_cast<unsigned char>(first)) || first == '-' || first == '+' || first == '.')) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);
}

class Statement {
 public:
  Statement(sqlite3* db, const std::string& path, const std::string& sql) : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), static_cast<int>(sql.size()), &stmt_, nullptr) != SQLITE_OK) fail();
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, int64_t value) { return check(sqlite3_bind_int64(stmt_, index, value)); }
  Statement& bind(int index, double value) { return check(sqlite3_bind_double(stmt_, index, value)); }
  Statement& bind(int index, const std::string& value) {
    return check(sqlite3_bind_text(stmt_, index, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT));
  }
  Statement& bindNull(int index) { return check(sqlite3_bind_null(stmt_, index)); }

  // True while a row is available.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail();
  }
  void run() {
    step();
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  int64_t integer(int column) const { return sqlite3_column_int64(stmt_, column); }
  std::string text(int column) const {
    const unsigned char* text = sqlite3_column_text(stmt_, column);
    return text ? std::string(reinterpret_cast<const char*>(text), sqlite3_column_bytes(stmt_, column)) : "";
  }
  bool isNull(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }
  sqlite3_stmt* get() const { return stmt_; }

 private:
  Statement& check(int rc) {
    if (rc != SQLITE_OK) fail();
    return *this;
  }
  [[noreturn]] void fail() const {
    throw ResultsDatabaseError(path_ + ": " + sqlite3_errmsg(db_), sqlite3_extended_errcode(db_));
  }

  sqlite3* db_;
  const std::string& path_;
  sqlite3_stmt* stmt_ = nullptr;
};

int64_t pragmaInteger(sqlite3* db, const std::string& path, const std::string& pragma) {
  Statement s(db, path, "PRAGMA " + pragma);
  return s.step() ? s.integer(0) : 0;
}

std::string realText(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return jsonNumber(value);
}

struct Entry {
  std::string key;
  std::string text;
  bool numeric = false;
  double value = 0.0;
  bool is_null = false;
};

// The map `node[field]` of a result JSON as entries; strict_text: every value is text that may
// spell a number (params), otherwise a JSON number, string or null (metrics).
std::vector<Entry> readEntries(const YAML::Node& root, const char* field, bool strict_text, const std::string& where) {
  const YAML::Node node = root[field];
  if (!node || !node.IsMap()) throw ResultsDatabaseError(where + ": result JSON has no \"" + field + "\" object");
  std::vector<Entry> entries;
  entries.reserve(node.size());
  for (const auto& item : node) {
    Entry e;
    e.key = item.first.as<std::string>();
    const YAML::Node& value = item.second;
    if (value.IsNull()) {
      e.is_null = true;
    } else if (value.IsScalar()) {
      e.text = value.Scalar();
      const bool quoted = value.Tag() == "!";
      if (!quoted || strict_text) e.numeric = parseNumber(e.text, e.value);
      if (!quoted && !e.numeric && !strict_text)
        throw ResultsDatabaseError(where + ": metric '" + e.key + "': expected a number or a string, got " + e.text);
    } else {
      throw ResultsDatabaseError(where + ": " + field + " '" + e.key + "': expected a scalar value");
    }
    entries.push_back(std::move(e));
  }
  return entries;
}

}  // namespace

std::string sqlStringLiteral(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string sqlIdentifier(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}


std::string sqliteFileUri(const std::string& path, const std::string& query) {
  std::string uri = "file:";
  for (const char c : std::filesystem::absolute(path).string()) {
    if (c == '%' || c == '?' || c == '#') {
      char escaped[4];
      std::snprintf(escaped, sizeof escaped, "%%%02X", static_cast<unsigned char>(c));
      uri += escaped;
    } else {
      uri += c;
    }
  }
  return query.empty() ? uri : uri + "?" + query;
}

namespace {

// The names of the tables in `db`'s main schema, in creation order (SQLite's own tables left out).
std::vector<std::string> tableNames(sqlite3* db, const std::string& path) {
  std::vector<std::string> names;
  Statement s(db, path, "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite\\_%' ESCAPE '\\'"
                        " ORDER BY rowid");
  while (s.step()) names.push_back(s.text(0));
  return names;
}

std::vector<std::string> columnNames(sqlite3* db, const std::string& path, const std::string& table) {
  std::vector<std::string> names;
  Statement s(db, path, "SELECT name FROM pragma_table_info(?) ORDER BY cid");
  s.bind(1, table);
  while (s.step()) names.push_back(s.text(0));
  return names;
}

// SQLite leaves the -wal and -shm files a read-only connection to a WAL file made: only a
// connection that may write removes them, at its close and when it is the file's last. One such
// connection, reading the schema, does it when the -wal is empty (nobody wrote meanwhile: its
// close checkpoints nothing, so the database file is not written); otherwise they stay, as any
// writer leaves them. Best effort: nothing is reported.
void removeWalFilesLeftByReading(const std::string& path) {
  std::error_code ec;
  const bool wal = std::filesystem::exists(path + "-wal", ec);
  if (!wal && !std::filesystem::exists(path + "-shm", ec)) return;
  if (wal && std::filesystem::file_size(path + "-wal", ec) != 0) return;
  sqlite3* handle = nullptr;
  if (sqlite3_open_v2(sqliteFileUri(path).c_str(), &handle, SQLITE_OPEN_READWRITE | SQLITE_OPEN_URI, nullptr) == SQLITE_OK &&
      sqlite3_db_readonly(handle, "main") == 0)
    sqlite3_exec(handle, "SELECT COUNT(*) FROM sqlite_master", nullptr, nullptr, nullptr);
  sqlite3_close(handle);
}

}  // namespace

const std::vector<SchemaTable>& ResultsDatabase::schemaTables() {
  static const std::vector<SchemaTable> tables = [] {
    sqlite3* db = nullptr;
    if (sqlite3_open_v2(":memory:", &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK)
      throw ResultsDatabaseError("schema: cannot open an in-memory database");
    std::unique_ptr<sqlite3, int (*)(sqlite3*)> owner(db, sqlite3_close);
    const std::string where = "schema";
    std::vector<SchemaTable> result;
    const auto add = [&](const char* sql, bool optional) {
      if (sqlite3_exec(db, sql, nullptr, nullptr, nullptr) != SQLITE_OK)
        throw ResultsDatabaseError(where + ": " + sqlite3_errmsg(db));
      for (const std::string& name : tableNames(db, where)) {
        bool known = false;
        for (const SchemaTable& t : result) known = known || t.name == name;
        if (!known) result.push_back({name, columnNames(db, where, name), optional});
      }
    };
    add(kSchema, false);
    add(kTuningSchema, true);
    return result;
  }();
  return tables;
}

bool ResultsDatabaseError::storageFailed() const {
  switch (sqlite_code_ & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_CANTOPEN:
    case SQLITE_NOLFS:
    case SQLITE_NOMEM:  // out of memory: the machine's limit, as a full disk is
      return true;
    default:
      return false;
  }
}

ProcessIdentity processIdentity(int64_t pid) {
  ProcessIdentity id;
  id.pid = pid;
  id.boot_id = firstLineOf("/proc/sys/kernel/random/boot_id");
  // Fields after the parenthesised command name (which may hold spaces) start at field 3.
  const std::string stat = firstLineOf("/proc/" + std::to_string(pid) + "/stat");
  const size_t close = stat.rfind(')');
  if (close == std::string::npos) return id;
  std::istringstream fields(stat.substr(close + 1));
  std::string field;
  for (int number = 3; fields >> field; ++number)
    if (number == 22) {
      id.start_ticks = std::strtoll(field.c_str(), nullptr, 10);
      break;
    }
  return id;
}

bool claimerAlive(const std::string& host, int64_t pid, int64_t start_ticks, const std::string& boot_id) {
  if (host != hostName()) return true;  // another machine's process: cannot tell, assume alive
  if (!processAlive(pid)) return false;
  const ProcessIdentity now = processIdentity(pid);
  if (!boot_id.empty() && !now.boot_id.empty() && boot_id != now.boot_id) return false;
  if (start_ticks >= 0 && now.start_ticks >= 0 && start_ticks != now.start_ticks) return false;
  return true;
}

Provenance currentProvenance(const std::string& executable) {
  Provenance p;
  std::string binary = executable;
  if (binary.empty()) {
    std::error_code ec;
    binary = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  }
  try {
    if (!binary.empty()) p.binary_sha256 = sha256OfFile(binary);
  } catch (const std::runtime_error&) {
  }
  p.host = hostName();
  p.stairlab_version = STAIRLAB_VERSION;
  p.bullet_version = STAIRLAB_BULLET_VERSION;  // pkg-config's, at configure time: the store does not link Bullet
#if defined(__clang__)
  p.compiler = __VERSION__;
#elif defined(__GNUC__)
  p.compiler = std::string("GCC ") + __VERSION__;
#else
  p.compiler = "unknown";
#endif
  const std::string git = "git -C " + shellQuote(dataRoot()) + " ";
  std::string output;
  if (runCommand(git + "rev-parse HEAD 2>/dev/null", output)) {
    while (!output.empty() && std::isspace(static_cast<unsigned char>(output.back()))) output.pop_back();
    if (!output.empty()) p.git_commit = output;
    if (runCommand(git + "status --porcelain 2>/dev/null", output)) p.git_dirty = output.empty() ? 0 : 1;
  }
  if (p.git_commit == "unknown") p.git_commit = builtCommit();  // installed: no checkout to ask
  return p;
}

std::string ResultsDatabase::runHash(const std::string& config_json,
                                     const std::vector<std::pair<std::string, std::string>>& model_hashes) {
  std::string text = config_json + "\n";
  for (const auto& [key, hash] : model_hashes) text += key + " sha256=" + hash + "\n";
  return configHash(text);
}

std::string ResultsDatabase::configHash(const std::string& config_json) {
  const std::string root = dataRoot() + "/";
  std::string relative;
  relative.reserve(config_json.size());
  for (size_t i = 0; i < config_json.size();) {
    if (config_json.compare(i, root.size(), root) == 0) {
      i += root.size();
    } else {
      relative += config_json[i++];
    }
  }
  return sha256Hex(relative);
}

ResultsDatabase ResultsDatabase::open(const std::string& path) { return openChecked(path, false, false); }

ResultsDatabase ResultsDatabase::openReadOnly(const std::string& path) { return openForReading(path, false); }

ResultsDatabase ResultsDatabase::openForReading(const std::string& path, bool checking) {
  try {
    return openChecked(path, true, false, checking);
  } catch (const ResultsDatabaseError& e) {
    // No -shm can be made beside the file (read-only file system or directory): read the main
    // file as it is.
    const int code = e.sqliteCode() & 0xff;
    if (code != SQLITE_CANTOPEN && code != SQLITE_READONLY) throw;
    return openChecked(path, true, true, checking);
  }
}

void ResultsDatabase::checkBeforeWriting(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;
  if (std::filesystem::is_regular_file(path, ec) && std::filesystem::file_size(path, ec) == 0) return;
  openForReading(path, true).checkIntegrity();
}

void ResultsDatabase::checkIntegrity() {
  sqlite3_stmt* raw = nullptr;
  std::string problem;
  int rc = sqlite3_prepare_v2(db_, "PRAGMA quick_check(1)", -1, &raw, nullptr);
  std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> stmt(raw, sqlite3_finalize);
  if (rc == SQLITE_OK) rc = sqlite3_step(raw);
  if (rc == SQLITE_ROW) {
    const unsigned char* text = sqlite3_column_text(raw, 0);
    problem = text ? reinterpret_cast<const char*>(text) : "";
  } else if ((rc & 0xff) == SQLITE_CORRUPT || (rc & 0xff) == SQLITE_NOTADB) {
    problem = sqlite3_errmsg(db_);
  } else {
    throw ResultsDatabaseError(path_ + ": PRAGMA quick_check: " + sqlite3_errmsg(db_), sqlite3_extended_errcode(db_));
  }
  if (problem == "ok") return;
  for (char& c : problem)
    if (c == '\n' || c == '\r') c = ' ';
  throw ResultsDatabaseError(path_ + ": fails SQLite's integrity check (" + problem +
                             "), expected an intact results database: nothing written");
}

void ResultsDatabase::ensureTuningTables() {
  if (!sqlite3_get_autocommit(db_)) {  // inside the caller's transaction (`stairlab merge`)
    exec(kTuningSchema);
    return;
  }
  beginImmediate();
  inTransaction(db_, [&] {
    exec(kTuningSchema);
    exec("COMMIT");
    return 0;
  });
}

void ResultsDatabase::checkSchemaTables(int64_t version) {
  const std::vector<std::string> present = tableNames(db_, path_);
  std::vector<std::string> required;
  for (const SchemaTable& table : schemaTables())
    if (!table.optional) required.push_back(table.name);
  for (const SchemaTable& table : schemaTables()) {
    if (std::find(present.begin(), present.end(), table.name) == present.end()) {
      if (table.optional) continue;
      throw ResultsDatabaseError(path_ + ": not a stairlab results database (no table '" + table.name + "', expected " +
                                 joinWords(required, ", ") + ")");
    }
    std::vector<std::string> expected = table.columns;
    if (version == 1 && table.name == "runs")
      for (const auto& added : kVersion2RunColumns) expected.erase(std::remove(expected.begin(), expected.end(), added[0]), expected.end());
    std::vector<std::string> got = columnNames(db_, path_, table.name);
    std::vector<std::string> expected_sorted = expected, got_sorted = got;
    std::sort(expected_sorted.begin(), expected_sorted.end());
    std::sort(got_sorted.begin(), got_sorted.end());
    if (got_sorted != expected_sorted)
      throw ResultsDatabaseError(path_ + ": not a stairlab results database (table '" + table.name + "' has columns " +
                                 joinWords(got, ", ") + ", expected " + joinWords(expected, ", ") + ")");
  }
}

ResultsDatabase ResultsDatabase::openChecked(const std::string& path, bool read_only, bool immutable,
                                             bool checking) {
  namespace fs = std::filesystem;
  const fs::path file(path);
  const fs::path parent = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw ResultsDatabaseError(path + ": directory " + parent.string() + " does not exist");
  const bool exists = fs::exists(file, ec);
  if (exists && fs::is_directory(file, ec)) throw ResultsDatabaseError(path + ": is a directory, expected a results database");
  if (!exists && read_only) throw ResultsDatabaseError(path + ": no such results database");
  if (exists && fs::file_size(file, ec) > 0) {
    char magic[16] = {};
    std::ifstream in(file, std::ios::binary);
    in.read(magic, sizeof magic);
    if (!in || std::string(magic, sizeof magic) != std::string("SQLite format 3\0", 16))
      throw ResultsDatabaseError(path + ": not an SQLite file, expected a stairlab results database (schema version " +
                                 std::to_string(kSchemaVersion) + ")");
  }

  const bool wal_files_before = fs::exists(path + "-wal", ec) || fs::exists(path + "-shm", ec);
  sqlite3* handle = nullptr;
  const int flags = (read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE)) | SQLITE_OPEN_URI;
  const std::string name = sqliteFileUri(path, immutable ? "immutable=1" : "");
  if (sqlite3_open_v2(name.c_str(), &handle, flags, nullptr) != SQLITE_OK) {
    const std::string message = handle ? sqlite3_errmsg(handle) : "out of memory";
    const int code = handle ? sqlite3_extended_errcode(handle) : SQLITE_NOMEM;
    sqlite3_close(handle);
    throw ResultsDatabaseError(path + ": " + message, code);
  }
  if (read_only) sqlite3_limit(handle, SQLITE_LIMIT_ATTACHED, 0);
  ResultsDatabase db(handle, path);
  db.remove_wal_files_ = read_only && !immutable && !wal_files_before;
  sqlite3_busy_timeout(handle, kBusyTimeoutMs);

  const auto describe = [&](int64_t version, int64_t objects) -> std::string {
    if (version == 0 && objects > 0)
      return path + ": not a stairlab results database (SQLite user_version 0, expected " +
             std::to_string(kSchemaVersion) + ")";
    return path + ": results database schema version " + std::to_string(version) + ", this stairlab reads version " +
           std::to_string(kSchemaVersion);
  };
  // Version and contents read in one snapshot: another process may be creating the schema now.
  db.execRetryingWhileBusy("BEGIN; SELECT COUNT(*) FROM sqlite_master");
  int64_t version = pragmaInteger(handle, path, "user_version");
  int64_t objects = 0;
  {
    Statement count(handle, path, "SELECT COUNT(*) FROM sqlite_master");
    objects = count.step() ? count.integer(0) : 0;
  }
  db.exec("COMMIT");
  if (version == 0 && objects == 0) {
    if (checking) return db;  // open() makes it one
    if (read_only) throw ResultsDatabaseError(path + ": empty database, expected a stairlab results database");
    db.execRetryingWhileBusy("PRAGMA journal_mode = WAL");
    db.beginImmediate();
    try {
      version = pragmaInteger(handle, path, "user_version");
      Statement count(handle, path, "SELECT COUNT(*) FROM sqlite_master");
      objects = count.step() ? count.integer(0) : 0;
      if (version == 0 && objects == 0) {  // not created meanwhile by another process
        db.exec(kSchema);
        db.updateResultColumns({}, {});
        db.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
        version = kSchemaVersion;
      }
      db.exec("COMMIT");
    } catch (...) {
      sqlite3_exec(handle, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }
  if (version == 1 && read_only && !checking)
    throw ResultsDatabaseError(path + ": results database schema version 1; run `stairlab sweep` on it once to migrate "
                               "it to version " + std::to_string(kSchemaVersion));
  if (version != kSchemaVersion && version != 1) throw ResultsDatabaseError(describe(version, objects));
  db.checkSchemaTables(version);
  if (version == 1 && !read_only) db.migrateFromVersion1();
  if (!read_only) db.execRetryingWhileBusy("PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL");
  db.exec("PRAGMA foreign_keys = ON");
  return db;
}

ResultsDatabase::ResultsDatabase(ResultsDatabase&& other) noexcept
    : db_(other.db_),
      path_(std::move(other.path_)),
      remove_wal_files_(other.remove_wal_files_),
      provenance_set_(other.provenance_set_),
      provenance_(std::move(other.provenance_)) {
  other.db_ = nullptr;
  other.remove_wal_files_ = false;
}

void ResultsDatabase::migrateFromVersion1() {
  beginImmediate();
  inTransaction(db_, [&] {
    if (pragmaInteger(db_, path_, "user_version") == 1) {
      for (const auto& [column, type] : kVersion2RunColumns)
        exec(std::string("ALTER TABLE runs ADD COLUMN ") + column + " " + type);
      exec("UPDATE runs SET git_commit = (SELECT git_commit FROM experiments e WHERE e.id = runs.experiment_id),"
           " git_dirty = (SELECT git_dirty FROM experiments e WHERE e.id = runs.experiment_id),"
           " stairlab_version = (SELECT stairlab_version FROM experiments e WHERE e.id = runs.experiment_id)");
      updateResultColumns({}, {});
      exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
    }
    exec("COMMIT");
    return 0;
  });
}

ResultsDatabase& ResultsDatabase::operator=(ResultsDatabase&& other) noexcept {
  if (this != &other) {
    close();
    db_ = other.db_;
    path_ = std::move(other.path_);
    remove_wal_files_ = other.remove_wal_files_;
    provenance_set_ = other.provenance_set_;
    provenance_ = std::move(other.provenance_);
    other.db_ = nullptr;
    other.remove_wal_files_ = false;
  }
  return *this;
}

ResultsDatabase::~ResultsDatabase() { close(); }

void ResultsDatabase::close() {
  if (!db_) return;
  sqlite3_close(db_);
  db_ = nullptr;
  if (remove_wal_files_) removeWalFilesLeftByReading(path_);
  remove_wal_files_ = false;
}

void ResultsDatabase::exec(const std::string& sql) {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string text = message ? message : sqlite3_errmsg(db_);
    sqlite3_free(message);
    throw ResultsDatabaseError(path_ + ": " + text, sqlite3_extended_errcode(db_));
  }
}

void ResultsDatabase::execRetryingWhileBusy(const std::string& sql) {
  for (int attempt = 1;; ++attempt) {
    char* message = nullptr;
    const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
    if (rc == SQLITE_OK) return;
    const std::string text = message ? message : sqlite3_errmsg(db_);
    sqlite3_free(message);
    if ((rc != SQLITE_BUSY && rc != SQLITE_LOCKED) || attempt == kBeginAttempts)
      throw ResultsDatabaseError(path_ + ": " + text + " (" + sql + ", attempt " + std::to_string(attempt) + ")", rc);
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    std::this_thread::sleep_for(std::chrono::milliseconds(10 * attempt));
  }
}

void ResultsDatabase::beginImmediate() {
  for (int attempt = 1;; ++attempt) {
    const int rc = sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
    if (rc == SQLITE_OK) return;
    if ((rc != SQLITE_BUSY && rc != SQLITE_LOCKED) || attempt == kBeginAttempts)
      throw ResultsDatabaseError(path_ + ": " + sqlite3_errmsg(db_) + " (BEGIN IMMEDIATE, attempt " +
                                     std::to_string(attempt) + ")",
                                 rc);
    std::this_thread::sleep_for(std::chrono::milliseconds(50 * attempt));
  }
}

int64_t ResultsDatabase::ensureExperiment(const ExperimentInfo& info) {
  const std::string hash = info.file_hash.empty() ? sha256Hex(info.file_content) : info.file_hash;
  const auto find = [&]() -> int64_t {
    Statement s(db_, path_, "SELECT id FROM experiments WHERE name = ? AND file_hash = ?");
    s.bind(1, info.name).bind(2, hash);
    return s.step() ? s.integer(0) : 0;
  };
  if (const int64_t id = find()) return id;
  if (!provenance_set_) setProvenance(currentProvenance());
  const Provenance& p = provenance_;
  beginImmediate();
  return inTransaction(db_, [&] {
    int64_t id = find();
    if (!id) {
      Statement s(db_, path_,
                  "INSERT INTO experiments (name, file_path, file_content, file_hash, created_at, git_commit, git_dirty,"
                  " host, stairlab_version, bullet_version, compiler) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
      s.bind(1, info.name).bind(2, info.file_path).bind(3, info.file_content).bind(4, hash).bind(5, utcNow());
      s.bind(6, p.git_commit);
      if (p.git_dirty < 0) {
        s.bindNull(7);
      } else {
        s.bind(7, static_cast<int64_t>(p.git_dirty));
      }
      s.bind(8, p.host).bind(9, p.stairlab_version).bind(10, p.bullet_version).bind(11, p.compiler);
      s.run();
      id = sqlite3_last_insert_rowid(db_);
    }
    exec("COMMIT");
    return id;
  });
}

void ResultsDatabase::setProvenance(const Provenance& provenance) {
  provenance_ = provenance;
  provenance_set_ = true;
}

RunClaim ResultsDatabase::claimRun(int64_t experiment, const std::string& config_hash, const std::string& config_json,
                                   unsigned seed, bool retry_failed, const RunAssets& assets) {
  const std::string host = hostName();
  const ProcessIdentity me = processIdentity(::getpid());
  if (!provenance_set_) setProvenance(currentProvenance());
  const Provenance& p = provenance_;
  // Columns 3.. of both statements: claimer, then provenance, then assets.
  const auto bindClaimer = [&](Statement& s, int first) {
    s.bind(first, host).bind(first + 1, me.pid);
    if (me.start_ticks >= 0) {
      s.bind(first + 2, me.start_ticks);
    } else {
      s.bindNull(first + 2);
    }
    s.bind(first + 3, me.boot_id).bind(first + 4, p.git_commit);
    if (p.git_dirty < 0) {
      s.bindNull(first + 5);
    } else {
      s.bind(first + 5, static_cast<int64_t>(p.git_dirty));
    }
    s.bind(first + 6, p.stairlab_version).bind(first + 7, p.binary_sha256);
    s.bind(first + 8, assets.urdf_sha256).bind(first + 9, assets.assets_json);
  };
  beginImmediate();
  return inTransaction(db_, [&] {
    RunClaim claim;
    Statement find(db_, path_,
                   "SELECT id, status, host, pid, pid_start, boot_id FROM runs WHERE experiment_id = ? AND config_hash = ?");
    find.bind(1, experiment).bind(2, config_hash);
    if (!find.step()) {
      Statement insert(db_, path_,
                       "INSERT INTO runs (experiment_id, config_hash, config_json, seed, status, started_at, host, pid,"
                       " pid_start, boot_id, git_commit, git_dirty, stairlab_version, binary_sha256, urdf_sha256,"
                       " assets_json) VALUES (?, ?, ?, ?, 'running', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
      insert.bind(1, experiment).bind(2, config_hash).bind(3, config_json).bind(4, static_cast<int64_t>(seed));
      insert.bind(5, utcNow());
      bindClaimer(insert, 6);
      insert.run();
      claim.run_id = sqlite3_last_insert_rowid(db_);
      claim.action = RunClaim::Action::kRun;
    } else {
      claim.run_id = find.integer(0);
      claim.previous_status = find.text(1);
      const std::string& status = claim.previous_status;
      bool reclaim = false;
      if (status == "running") {
        reclaim = find.text(2) == host &&
                  !claimerAlive(find.text(2), find.isNull(3) ? 0 : find.integer(3), find.isNull(4) ? -1 : find.integer(4),
                                find.text(5));
      } else if (status == "error") {
        reclaim = retry_failed;
      } else {
        reclaim = status == "interrupted" || status == "queued";
      }
      if (reclaim) {
        exec("DELETE FROM parameters WHERE run_id = " + std::to_string(claim.run_id));
        exec("DELETE FROM metrics WHERE run_id = " + std::to_string(claim.run_id));
        Statement update(db_, path_,
                         "UPDATE runs SET status = 'running', config_json = ?, seed = ?, started_at = ?, ended_at = NULL,"
                         " error = NULL, host = ?, pid = ?, pid_start = ?, boot_id = ?, git_commit = ?, git_dirty = ?,"
                         " stairlab_version = ?, binary_sha256 = ?, urdf_sha256 = ?, assets_json = ? WHERE id = ?");
        update.bind(1, config_json).bind(2, static_cast<int64_t>(seed)).bind(3, utcNow());
        bindClaimer(update, 4);
        update.bind(14, claim.run_id);
        update.run();
        claim.action = RunClaim::Action::kRun;
      }
    }
    exec("COMMIT");
    return claim;
  });
}

void ResultsDatabase::finishRun(int64_t run, const std::string& result_json) {
  const std::string where = path_ + ": finishRun(run " + std::to_string(run) + ")";
  YAML::Node root;
  try {
    root = YAML::Load(result_json);
  } catch (const YAML::Exception& e) {
    throw ResultsDatabaseError(where + ": result is not valid JSON: " + e.msg);
  }
  if (!root.IsMap()) throw ResultsDatabaseError(where + ": result JSON is not an object");
  const std::vector<Entry> params = readEntries(root, "params", true, where);
  const std::vector<Entry> metrics = readEntries(root, "metrics", false, where);

  beginImmediate();
  inTransaction(db_, [&] {
    {
      Statement status(db_, path_, "SELECT status FROM runs WHERE id = ?");
      status.bind(1, run);
      if (!status.step()) throw ResultsDatabaseError(where + ": no such run");
      if (status.text(0) != "running")
        throw ResultsDatabaseError(where + ": run is " + status.text(0) + ", expected running");
    }
    exec("DELETE FROM parameters WHERE run_id = " + std::to_string(run));
    exec("DELETE FROM metrics WHERE run_id = " + std::to_string(run));
    Statement insert_param(db_, path_, "INSERT INTO parameters (run_id, key, value_text, value_real) VALUES (?, ?, ?, ?)");
    for (const Entry& e : params) {
      insert_param.bind(1, run).bind(2, e.key).bind(3, e.text);
      if (e.numeric) {
        insert_param.bind(4, e.value);
      } else {
        insert_param.bindNull(4);
      }
      insert_param.run();
    }
    Statement insert_metric(db_, path_, "INSERT INTO metrics (run_id, name, value_real, value_text) VALUES (?, ?, ?, ?)");
    for (const Entry& e : metrics) {
      insert_metric.bind(1, run).bind(2, e.key);
      if (e.numeric) {
        insert_metric.bind(3, e.value).bindNull(4);
      } else if (e.is_null) {
        insert_metric.bindNull(3).bindNull(4);
      } else {
        insert_metric.bindNull(3).bind(4, e.text);
      }
      insert_metric.run();
    }
    Statement done(db_, path_, "UPDATE runs SET status = 'done', error = NULL, ended_at = ? WHERE id = ?");
    done.bind(1, utcNow()).bind(2, run);
    done.run();
    std::vector<std::string> param_keys, metric_names;
    for (const Entry& e : params) param_keys.push_back(e.key);
    for (const Entry& e : metrics) metric_names.push_back(e.key);
    updateResultColumns(param_keys, metric_names);
    exec("COMMIT");
    return 0;
  });
}

void ResultsDatabase::failRun(int64_t run, const std::string& error) {
  std::string line = error;
  for (char& c : line)
    if (c == '\n' || c == '\r') c = ' ';
  beginImmediate();
  inTransaction(db_, [&] {
    Statement s(db_, path_, "UPDATE runs SET status = 'error', error = ?, ended_at = ? WHERE id = ?");
    s.bind(1, line).bind(2, utcNow()).bind(3, run);
    s.run();
    exec("COMMIT");
    return 0;
  });
}

void ResultsDatabase::interruptRun(int64_t run) {
  beginImmediate();
  inTransaction(db_, [&] {
    Statement s(db_, path_, "UPDATE runs SET status = 'interrupted', ended_at = ? WHERE id = ?");
    s.bind(1, utcNow()).bind(2, run);
    s.run();
    exec("COMMIT");
    return 0;
  });
}

void ResultsDatabase::interruptRuns(const std::vector<int64_t>& runs) {
  if (runs.empty()) return;
  beginImmediate();
  inTransaction(db_, [&] {
    Statement s(db_, path_, "UPDATE runs SET status = 'interrupted', ended_at = ? WHERE id = ? AND status = 'running'");
    const std::string now = utcNow();
    for (const int64_t run : runs) {
      s.bind(1, now).bind(2, run);
      s.run();
    }
    exec("COMMIT");
    return 0;
  });
}

std::map<std::string, int> ResultsDatabase::statusCounts(int64_t experiment) {
  std::map<std::string, int> counts = {{"queued", 0}, {"running", 0}, {"done", 0}, {"error", 0}, {"interrupted", 0}};
  Statement s(db_, path_, "SELECT status, COUNT(*) FROM runs WHERE experiment_id = ? GROUP BY status");
  s.bind(1, experiment);
  while (s.step()) counts[s.text(0)] = static_cast<int>(s.integer(1));
  return counts;
}

namespace {

// What the authorizer of a guarded query saw first that it refused.
struct QueryGuard {
  QueryScope scope;
  std::string refused;
};

bool isOneOf(const char* text, std::initializer_list<const char*> names) {
  if (!text) return false;
  for (const char* name : names)
    if (sqlite3_stricmp(text, name) == 0) return true;
  return false;
}

extern "C" int authorizeQuery(void* data, int action, const char* a, const char* b, const char*, const char* view) {
  auto* guard = static_cast<QueryGuard*>(data);
  const auto refuse = [&](const std::string& what) {
    if (guard->refused.empty()) guard->refused = what;
    return SQLITE_DENY;
  };
  switch (action) {
    case SQLITE_SELECT:
    case SQLITE_RECURSIVE:
      return SQLITE_OK;
    case SQLITE_FUNCTION:
      return isOneOf(b, {"load_extension", "readfile", "writefile", "edit", "fts3_tokenizer"})
                 ? refuse(std::string("function ") + b)
                 : SQLITE_OK;
    case SQLITE_READ:
      if (guard->scope == QueryScope::kReadOnly) return SQLITE_OK;
      if (isOneOf(a, {"results"}) || isOneOf(view, {"results"})) return SQLITE_OK;
      // No column: a table is scanned for its rows alone (a view's join, count(*)); no data leaks.
      if (b && !*b) return SQLITE_OK;
      return refuse(std::string("reading table ") + (a ? a : "?") + " (only the results view)");
    case SQLITE_PRAGMA:
      if (guard->scope == QueryScope::kReadOnly && !b &&
          isOneOf(a, {"table_info", "table_xinfo", "index_list", "index_info", "index_xinfo", "foreign_key_list",
                      "user_version", "schema_version", "page_count", "page_size", "journal_mode"}))
        return SQLITE_OK;
      if (guard->scope == QueryScope::kReadOnly && b &&
          isOneOf(a, {"table_info", "table_xinfo", "index_list", "index_info", "index_xinfo", "foreign_key_list"}))
        return SQLITE_OK;
      return refuse(std::string("PRAGMA ") + (a ? a : "?") + (b ? std::string(" = ") + b : std::string()));
    case SQLITE_ATTACH: return refuse("ATTACH");
    case SQLITE_DETACH: return refuse("DETACH");
    default: return refuse("statements other than SELECT (action " + std::to_string(action) + ")");
  }
}

extern "C" int pastDeadline(void* data) { return static_cast<const QueryDeadline*>(data)->passed() ? 1 : 0; }

// True when `text` holds no further statement: only white space, semicolons and SQL comments
// ("-- to the end of the line", "/* ... */", an unclosed one running to the end, as SQLite reads it).
bool onlySeparators(const char* text) {
  for (const char* c = text; *c;) {
    if (std::isspace(static_cast<unsigned char>(*c)) || *c == ';') {
      ++c;
    } else if (c[0] == '-' && c[1] == '-') {
      while (*c && *c != '\n') ++c;
    } else if (c[0] == '/' && c[1] == '*') {
      const char* end = std::strstr(c + 2, "*/");
      if (!end) return true;
      c = end + 2;
    } else {
      return false;
    }
  }
  return true;
}

// "16 MiB" for a whole number of MiB, else the bytes.
std::string byteSize(size_t bytes) {
  if (bytes % (1u << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

}  // namespace

QueryDeadline::QueryDeadline(std::string path, double timeout_s)
    : path_(std::move(path)), timeout_s_(timeout_s),
      at_(std::chrono::steady_clock::now() +
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(timeout_s > 0.0 ? timeout_s : 0.0))) {}

void QueryDeadline::check() const {
  if (passed()) fail();
}

void QueryDeadline::fail() const {
  char limit[32];
  std::snprintf(limit, sizeof limit, "%g", timeout_s_);
  throw ResultsDatabaseError(path_ + ": query stopped after " + std::string(limit) + " s (the time limit, --timeout)");
}

QueryResult ResultsDatabase::query(const std::string& sql, QueryScope scope, double timeout_s) {
  QueryResult result;
  const QueryDeadline deadline(path_, timeout_s);
  forEachRow(
      sql, scope, QueryLimits{&deadline, 0}, [&](const std::vector<std::string>& columns) { result.columns = columns; },
      [&](std::vector<QueryCell>& row) { result.rows.push_back(std::move(row)); });
  return result;
}

void ResultsDatabase::forEachRow(const std::string& sql, QueryScope scope, const QueryLimits& limits,
                                 const std::function<void(const std::vector<std::string>& columns)>& on_columns,
                                 const std::function<void(std::vector<QueryCell>& row)>& on_row) {
  // SQLite's own length limit for this statement, restored after it.
  struct LengthLimit {
    sqlite3* db;
    int previous = -1;
    ~LengthLimit() {
      if (previous >= 0) sqlite3_limit(db, SQLITE_LIMIT_LENGTH, previous);
    }
  } length_limit{db_};
  const size_t built_limit = limits.max_value_bytes * QueryLimits::kLengthFactor;
  if (limits.max_value_bytes > 0 && built_limit < static_cast<size_t>(sqlite3_limit(db_, SQLITE_LIMIT_LENGTH, -1)))
    length_limit.previous = sqlite3_limit(db_, SQLITE_LIMIT_LENGTH, static_cast<int>(built_limit));
  const auto too_big = [&] {
    return ResultsDatabaseError(path_ + ": the query builds a value over " + byteSize(built_limit) +
                                " (the limit of a value inside a query; one printed holds at most " +
                                byteSize(limits.max_value_bytes) + ")");
  };
  QueryGuard guard{scope, ""};
  if (scope != QueryScope::kInternal) sqlite3_set_authorizer(db_, authorizeQuery, &guard);
  sqlite3_stmt* raw = nullptr;
  const char* tail = nullptr;
  const int prepared = sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &raw, &tail);
  sqlite3_set_authorizer(db_, nullptr, nullptr);
  std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> stmt(raw, sqlite3_finalize);
  const char* scope_name = scope == QueryScope::kResultsView ? "a condition on the results view" : "a read-only query";
  if (!guard.refused.empty()) throw ResultsDatabaseError(path_ + ": not allowed in " + scope_name + ": " + guard.refused);
  if (prepared == SQLITE_TOOBIG && length_limit.previous >= 0) throw too_big();
  if (prepared != SQLITE_OK)
    throw ResultsDatabaseError(path_ + ": " + sqlite3_errmsg(db_), sqlite3_extended_errcode(db_), sqlite3_errmsg(db_),
                               sqlite3_error_offset(db_));
  if (scope != QueryScope::kInternal && raw && !sqlite3_stmt_readonly(raw))
    throw ResultsDatabaseError(path_ + ": not allowed in " + scope_name + ": a statement that writes (" +
                               sql.substr(0, sql.find_first_of(" \t\n")) + ")");
  if (tail && !onlySeparators(tail))
    throw ResultsDatabaseError(path_ + ": one SQL statement expected, found more after '" +
                               std::string(sql.c_str(), tail) + "'");
  if (!stmt) throw ResultsDatabaseError(path_ + ": empty SQL statement");
  const int n = sqlite3_column_count(raw);
  std::vector<std::string> columns;
  for (int i = 0; i < n; ++i) columns.emplace_back(sqlite3_column_name(raw, i));
  on_columns(columns);
  const QueryDeadline* deadline = limits.deadline && limits.deadline->limited() ? limits.deadline : nullptr;
  struct ClearHandler {
    sqlite3* db;
    ~ClearHandler() { sqlite3_progress_handler(db, 0, nullptr, nullptr); }
  } clear{db_};
  if (deadline) sqlite3_progress_handler(db_, 10000, pastDeadline, const_cast<QueryDeadline*>(deadline));
  std::vector<QueryCell> row;
  for (int64_t row_number = 1;; ++row_number) {
    size_t row_bytes = 0;  // of its text and blob values
    const int rc = sqlite3_step(raw);
    if (rc == SQLITE_DONE) break;
    if (rc == SQLITE_INTERRUPT && deadline) deadline->fail();
    if (rc == SQLITE_TOOBIG && length_limit.previous >= 0) throw too_big();
    if (rc != SQLITE_ROW) throw ResultsDatabaseError(path_ + ": " + sqlite3_errmsg(db_), sqlite3_extended_errcode(db_));
    row.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      QueryCell& cell = row[static_cast<size_t>(i)];
      switch (sqlite3_column_type(raw, i)) {
        case SQLITE_NULL:
          cell.type = QueryCell::Type::kNull;
          cell.text.clear();
          break;
        case SQLITE_INTEGER:
          cell.type = QueryCell::Type::kInteger;
          cell.text = std::to_string(sqlite3_column_int64(raw, i));
          break;
        case SQLITE_FLOAT:
          cell.type = QueryCell::Type::kReal;
          cell.text = realText(sqlite3_column_double(raw, i));
          break;
        default: {
          cell.type = sqlite3_column_type(raw, i) == SQLITE_BLOB ? QueryCell::Type::kBlob : QueryCell::Type::kText;
          // The size first: a zeroblob(1e9) is not materialised to be refused. (For text, the
          // bytes are those of its UTF-8 form once sqlite3_column_text has made it.)
          if (cell.type == QueryCell::Type::kText) sqlite3_column_text(raw, i);
          const auto bytes = static_cast<size_t>(sqlite3_column_bytes(raw, i));
          if (limits.max_value_bytes > 0 && bytes > limits.max_value_bytes)
            throw ResultsDatabaseError(path_ + ": column '" + columns[static_cast<size_t>(i)] + "' of row " +
                                       std::to_string(row_number) + " holds " + std::to_string(bytes) + " bytes, more than the " +
                                       byteSize(limits.max_value_bytes) + " a query prints (select substr() or length() of it)");
          row_bytes += bytes;
          if (limits.max_value_bytes > 0 && row_bytes > built_limit)
            throw ResultsDatabaseError(path_ + ": row " + std::to_string(row_number) + " holds more than " +
                                       byteSize(built_limit) + " of text and blobs, the most a query prints in one row");
          const void* data = cell.type == QueryCell::Type::kBlob ? sqlite3_column_blob(raw, i)
                                                                 : static_cast<const void*>(sqlite3_column_text(raw, i));
          if (data) cell.text.assign(static_cast<const char*>(data), bytes);
          else cell.text.clear();
        }
      }
    }
    on_row(row);
    if (deadline) deadline->check();
  }
}

// Gives every parameter key and metric name not yet in result_columns a column name and, when
// any is new (or both lists are empty: a new database), recreates the results view.
void ResultsDatabase::updateResultColumns(const std::vector<std::string>& parameter_keys,
                                          const std::vector<std::string>& metric_names) {
  struct Column {
    std::string source, key, name;
  };
  std::vector<Column> columns;
  std::set<std::string> taken, known;
  for (const char* fixed : kFixedColumns) taken.insert(fixed);
  {
    Statement s(db_, path_, "SELECT source, key, column_name FROM result_columns ORDER BY position");
    while (s.step()) {
      columns.push_back({s.text(0), s.text(1), s.text(2)});
      taken.insert(lower(columns.back().name));
      known.insert(columns.back().source + "\n" + columns.back().key);
    }
  }
  const size_t known_count = columns.size();
  if (!parameter_keys.empty() || !metric_names.empty()) {
    Statement insert(db_, path_, "INSERT INTO result_columns (source, key, column_name) VALUES (?, ?, ?)");
    const auto add = [&](const std::string& source, const std::string& key) {
      if (known.count(source + "\n" + key)) return;
      // Components from the leaf outwards; a metric's parent group is "metrics".
      std::vector<std::string> parts;
      if (source == "metric") parts.push_back("metrics");
      size_t start = 0;
      for (size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1)
        parts.push_back(key.substr(start, dot - start));
      parts.push_back(key.substr(start));
      std::string name;
      for (size_t depth = 1; depth <= parts.size() && (name.empty() || taken.count(lower(name))); ++depth) {
        name = parts.back();
        for (size_t i = 1; i < depth; ++i) name = parts[parts.size() - 1 - i] + "_" + name;
      }
      const std::string base = name;
      for (int suffix = 2; taken.count(lower(name)); ++suffix) name = base + "_" + std::to_string(suffix);
      insert.bind(1, source).bind(2, key).bind(3, name);
      insert.run();
      taken.insert(lower(name));
      known.insert(source + "\n" + key);
      columns.push_back({source, key, name});
    };
    for (const std::string& key : parameter_keys) add("parameter", key);
    for (const std::string& name : metric_names) add("metric", name);
    if (columns.size() == known_count) return;
  }
  std::string sql =
      "CREATE VIEW results AS SELECT r.id AS run_id, e.name AS experiment, r.status AS status, r.seed AS seed,"
      " r.config_hash AS config_hash, r.error AS error";
  for (const Column& c : columns) {
    const bool is_param = c.source == "parameter";
    sql += ",\n  (SELECT COALESCE(value_real, value_text) FROM " + std::string(is_param ? "parameters" : "metrics") +
           " WHERE run_id = r.id AND " + (is_param ? "key" : "name") + " = " + sqlStringLiteral(c.key) + ") AS " +
           sqlIdentifier(c.name);
  }
  sql += "\nFROM runs r JOIN experiments e ON e.id = r.experiment_id";
  exec("DROP VIEW IF EXISTS results");
  exec(sql);
}

}  // namespace stairlab
