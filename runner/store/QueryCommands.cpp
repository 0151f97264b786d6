#include "runner/store/QueryCommands.h"

#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <new>
#include <optional>
#include <stdexcept>

#include <sqlite3.h>

#include "runner/common/CommandLineNumber.h"
#include "runner/common/ExitCode.h"
#include "runner/common/Json.h"
#include "runner/common/OutputFile.h"
#include "runner/common/StorageError.h"
#include "runner/store/SqliteHeapLimit.h"
#include "runner/store/ValueFormat.h"

namespace stairlab {
namespace {

// Terminal columns of UTF-8 text: one per code point.
size_t displayWidth(const std::string& text) {
  return static_cast<size_t>(
      std::count_if(text.begin(), text.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xc0) != 0x80; }));
}

bool isNumber(const QueryCell& cell) {
  return cell.type == QueryCell::Type::kInteger || cell.type == QueryCell::Type::kReal;
}

std::string jsonValue(const QueryCell& cell) {
  switch (cell.type) {
    case QueryCell::Type::kNull: return "null";
    case QueryCell::Type::kInteger: return cell.text;
    case QueryCell::Type::kReal:
      return cell.text == "nan" || cell.text == "inf" || cell.text == "-inf" ? "null" : cell.text;
    default: return jsonString(cell.text);
  }
}

// Bytes of the aligned table of `result`, from its column widths: header, rule and one line per
// row (a line is at most the widths and the two-space gaps, plus its newline).
size_t tableBytes(const QueryResult& result, const std::vector<size_t>& width) {
  size_t line = 1;
  for (size_t j = 0; j < width.size(); ++j) line += width[j] + (j ? 2 : 0);
  return line * (result.rows.size() + 2);
}

std::vector<size_t> columnWidths(const QueryResult& result) {
  std::vector<size_t> width(result.columns.size());
  for (size_t j = 0; j < width.size(); ++j) width[j] = displayWidth(result.columns[j]);
  for (const auto& row : result.rows)
    for (size_t j = 0; j < width.size(); ++j) width[j] = std::max(width[j], displayWidth(row[j].text));
  return width;
}

// The aligned table, line by line to `emit`.
template <class Emit>
void emitTable(const QueryResult& result, const std::vector<size_t>& width, Emit&& emit) {
  const size_t n = result.columns.size();
  if (n == 0) return;
  std::vector<bool> numeric(n, true);
  for (const auto& row : result.rows)
    for (size_t j = 0; j < n; ++j)
      if (row[j].type != QueryCell::Type::kNull && !isNumber(row[j])) numeric[j] = false;
  std::string out;
  const auto line = [&](const auto& cell_text) {
    out.clear();
    for (size_t j = 0; j < n; ++j) {
      const std::string& text = cell_text(j);
      if (j) out += "  ";
      const size_t pad = width[j] - displayWidth(text);
      if (numeric[j]) out.append(pad, ' ');
      out += text;
      if (!numeric[j]) out.append(pad, ' ');
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    out += '\n';
    emit(out);
  };
  line([&](size_t j) -> const std::string& { return result.columns[j]; });
  std::vector<std::string> rules(n);
  for (size_t j = 0; j < n; ++j) rules[j].assign(width[j], '-');
  line([&](size_t j) -> const std::string& { return rules[j]; });
  for (const auto& row : result.rows) line([&](size_t j) -> const std::string& { return row[j].text; });
}

std::string formatTable(const QueryResult& result) {
  std::string out;
  emitTable(result, columnWidths(result), [&](const std::string& line) { out += line; });
  return out;
}

// One CSV line of `cells` (their text) appended to `out`.
template <class Text>
void appendCsvLine(std::string& out, size_t n, Text&& text) {
  for (size_t j = 0; j < n; ++j) {
    if (j) out += ',';
    const std::string& t = text(j);
    if (t.find_first_of(",\"\r\n") == std::string::npos) {
      out += t;
      continue;
    }
    out += '"';
    for (const char c : t) {
      if (c == '"') out += '"';
      out += c;
    }
    out += '"';
  }
  out += '\n';
}

void appendCsvHeader(std::string& out, const std::vector<std::string>& columns) {
  appendCsvLine(out, columns.size(), [&](size_t j) -> const std::string& { return columns[j]; });
}

void appendCsvRow(std::string& out, const std::vector<QueryCell>& row) {
  appendCsvLine(out, row.size(), [&](size_t j) -> const std::string& { return row[j].text; });
}

// One JSON object of the row (no separator, no newline) appended to `out`.
void appendJsonRow(std::string& out, const std::vector<std::string>& columns, const std::vector<QueryCell>& row) {
  out += "  {";
  for (size_t j = 0; j < columns.size(); ++j) {
    if (j) out += ", ";
    out += jsonString(columns[j]);
    out += ": ";
    out += jsonValue(row[j]);
  }
  out += '}';
}

std::string formatCsv(const QueryResult& result) {
  std::string out;
  appendCsvHeader(out, result.columns);
  for (const auto& row : result.rows) appendCsvRow(out, row);
  return out;
}

std::string formatJson(const QueryResult& result) {
  if (result.rows.empty()) return "[]\n";
  std::string out = "[\n";
  for (size_t i = 0; i < result.rows.size(); ++i) {
    if (i) out += ",\n";
    appendJsonRow(out, result.columns, result.rows[i]);
  }
  return out + "\n]\n";
}

// stdout written as a query's rows come, in pieces, the query's deadline checked before each: a
// pipe or terminal is waited for (poll) only until the deadline, and there a piece is at most
// PIPE_BUF bytes, which a writable pipe takes without blocking. A failed write is a StorageError
// ("stdout: cannot write: REASON", exit 3); a reader gone raises SIGPIPE as for any tool.
class StdoutWriter {
 public:
  explicit StdoutWriter(const QueryDeadline& deadline) : deadline_(deadline) {
    std::cout.flush();
    std::fflush(stdout);
    struct stat st {};
    waits_ = ::fstat(STDOUT_FILENO, &st) != 0 || S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode) || S_ISCHR(st.st_mode);
    piece_ = waits_ ? PIPE_BUF : kBufferBytes;
    buffer_.reserve(kBufferBytes);
  }
  // `text` is buffered; whole pieces go out when the buffer is full.
  void write(const std::string& text) {
    if (buffer_.size() + text.size() < kBufferBytes) {
      buffer_ += text;
      return;
    }
    flush();
    if (text.size() >= kBufferBytes) writeOut(text.data(), text.size());
    else buffer_ = text;
  }
  void flush() {
    writeOut(buffer_.data(), buffer_.size());
    buffer_.clear();
  }

 private:
  static constexpr size_t kBufferBytes = 64 * 1024;

  void writeOut(const char* data, size_t size) {
    while (size > 0) {
      deadline_.check();
      if (waits_ && deadline_.limited()) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline_.at() - std::chrono::steady_clock::now());
        pollfd fd{STDOUT_FILENO, POLLOUT, 0};
        const int ready = ::poll(&fd, 1, static_cast<int>(std::clamp<int64_t>(left.count() + 1, 0, 1 << 30)));
        if (ready < 0 && errno == EINTR) continue;
        if (ready == 0) deadline_.fail();
      }
      const ssize_t n = ::write(STDOUT_FILENO, data, std::min(size, piece_));
      if (n < 0) {
        if (errno == EINTR || errno == EAGAIN) continue;
        throw StorageError(cannotWrite("-", "", std::strerror(errno)));
      }
      data += n;
      size -= static_cast<size_t>(n);
    }
  }

  const QueryDeadline& deadline_;
  std::string buffer_;
  bool waits_ = false;
  size_t piece_ = kBufferBytes;
};

// The limits of `query` and `export`: their deadline, the value cap (QueryCommands.h).
QueryLimits queryLimits(const QueryDeadline& deadline) { return QueryLimits{&deadline, kMaxQueryValueBytes}; }

int fail(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e) != nullptr) return exitOutOfMemory();
  std::cerr << "stairlab: " << e.what() << "\n";
  const auto* db_error = dynamic_cast<const ResultsDatabaseError*>(&e);
  const bool storage = dynamic_cast<const StorageError*>(&e) != nullptr || (db_error && db_error->storageFailed());
  return storage ? kExitStorageFailed : kExitBadInput;
}

namespace fs = std::filesystem;

bool isSqliteFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[16] = {};
  in.read(magic, sizeof magic);
  return in && std::string(magic, sizeof magic) == std::string("SQLite format 3\0", 16);
}

// An export target that would destroy data: the database, its journal files, or any SQLite file.
// Only a regular file is read for its header (a FIFO would block).
void refuseDatabaseTarget(const std::string& db_path, const std::string& target_path) {
  if (isStdoutPath(target_path)) return;
  const std::string where = "export --csv " + target_path + ": ";
  std::error_code ec;
  const fs::path target(target_path);
  const fs::path db = fs::weakly_canonical(db_path, ec);
  const fs::path resolved = fs::weakly_canonical(target, ec);
  if (fs::exists(target, ec) && fs::equivalent(target, db_path, ec))
    throw std::invalid_argument(where + "is the database itself; give a .csv file");
  for (const char* suffix : {"-wal", "-shm", "-journal"})
    if (resolved == fs::path(db.string() + suffix))
      throw std::invalid_argument(where + "is the database's " + std::string(suffix + 1) + " file; give a .csv file");
  if (fs::is_directory(target, ec)) throw std::invalid_argument(where + "is a directory, expected a file");
  if (fs::is_regular_file(target, ec) && isSqliteFile(target))
    throw std::invalid_argument(where + "is an SQLite file; refusing to overwrite it");
}

std::string indented(const std::string& text, const std::string& pad) {
  std::string out;
  size_t start = 0;
  for (size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1)
    out += pad + text.substr(start, end - start + 1);
  return out;
}

// The results-view column of a parameter key or metric name; empty when no run has it yet.
std::string columnOf(ResultsDatabase& db, const std::string& source, const std::string& key) {
  const QueryResult r = db.query("SELECT column_name FROM result_columns WHERE source = " + sqlStringLiteral(source) +
                                 " AND key = " + sqlStringLiteral(key));
  return r.rows.empty() ? "" : r.rows[0][0].text;
}

// The parameters that vary across the experiment's done runs, each value with its done and fallen
// runs.
void printAxes(ResultsDatabase& db, const std::string& runs_of_experiment, const std::string& fell_column) {
  const QueryResult axes = db.query(
      "SELECT p.key FROM parameters p WHERE p.run_id IN (" + runs_of_experiment +
      ") GROUP BY p.key HAVING COUNT(DISTINCT p.value_text) > 1 ORDER BY p.key");
  if (axes.rows.empty()) return;
  std::cout << "  axes (done runs, fell per value):\n";
  for (const auto& axis : axes.rows) {
    const std::string fell = fell_column.empty()
                                 ? std::string("0")
                                 : "(SELECT COALESCE(value_real, 0) FROM metrics m WHERE m.run_id = p.run_id AND m.name = 'fell')";
    const QueryResult values = db.query("SELECT p.value_text, COUNT(*), SUM(" + fell + " != 0), MIN(p.value_real) AS v FROM parameters p"
                                        " WHERE p.key = " + sqlStringLiteral(axis[0].text) + " AND p.run_id IN (" +
                                        runs_of_experiment + ") GROUP BY p.value_text ORDER BY v, p.value_text");
    std::cout << "    " << axis[0].text << ":";
    for (size_t i = 0; i < values.rows.size(); ++i)
      std::cout << (i ? "," : "") << " " << values.rows[i][0].text << " (" << values.rows[i][1].text << " done, "
                << values.rows[i][2].text << " fell)";
    std::cout << "\n";
  }
}

void printErrors(ResultsDatabase& db, const std::string& experiment) {
  const QueryResult errors = db.query("SELECT COUNT(*), COALESCE(error, '') FROM runs WHERE experiment_id = " + experiment +
                                      " AND status = 'error' GROUP BY error ORDER BY COUNT(*) DESC, error");
  if (errors.rows.empty()) return;
  std::cout << "  errors:\n";
  for (const auto& row : errors.rows) std::cout << "    " << row[0].text << " x " << row[1].text << "\n";
}

// `running` rows whose claimer is no longer that process on this host.
void printStaleRuns(ResultsDatabase& db, const std::string& experiment) {
  const QueryResult running = db.query(
      "SELECT id, COALESCE(host, ''), COALESCE(pid, 0), COALESCE(pid_start, -1), COALESCE(boot_id, ''), started_at"
      " FROM runs WHERE experiment_id = " + experiment + " AND status = 'running' ORDER BY id");
  std::vector<std::string> stale;
  for (const auto& row : running.rows)
    if (!claimerAlive(row[1].text, std::stoll(row[2].text), std::stoll(row[3].text), row[4].text))
      stale.push_back("run " + row[0].text + " (pid " + row[2].text + ", started " + row[5].text + ")");
  if (stale.empty()) return;
  std::cout << "  stale running rows (their process is gone; the next sweep runs them again): " << stale.size() << "\n";
  for (const std::string& line : stale) std::cout << "    " << line << "\n";
}

// Runs grouped by what produced them, printed only when they differ.
void printProvenanceGroups(ResultsDatabase& db, const std::string& experiment) {
  const QueryResult groups = db.query(
      "SELECT COALESCE(git_commit, 'unknown'), git_dirty, COALESCE(binary_sha256, ''), COALESCE(urdf_sha256, ''), COUNT(*)"
      " FROM runs WHERE experiment_id = " + experiment + " GROUP BY 1, 2, 3, 4 ORDER BY MIN(id)");
  if (groups.rows.size() < 2) return;
  std::cout << "  provenance differs across runs (" << groups.rows.size() << " groups):\n";
  for (const auto& g : groups.rows) {
    const std::string dirty = g[1].type == QueryCell::Type::kNull ? " (dirty: unknown)" : g[1].text == "1" ? " (dirty)" : "";
    std::cout << "    " << g[4].text << " runs: git " << g[0].text.substr(0, 12) << dirty << ", binary "
              << (g[2].text.empty() ? "unknown" : g[2].text.substr(0, 12)) << ", urdf "
              << (g[3].text.empty() ? "unknown" : g[3].text.substr(0, 12)) << "\n";
  }
}

}  // namespace

std::string formatQueryResult(const QueryResult& result, const std::string& format) {
  if (format == "table") return formatTable(result);
  if (format == "csv") return formatCsv(result);
  if (format == "json") return formatJson(result);
  throw std::invalid_argument("query format: " + format + " (expected table, csv or json)");
}

namespace {

const std::string kResultsWhere = "SELECT * FROM results";

// A --where condition SQLite refused, quoting what the user typed: SQLite points at the closing
// parenthesis stairlab adds when the condition is incomplete ("fell =").
ResultsDatabaseError whereError(const ResultsDatabaseError& e, const std::string& db_path, const std::string& where_expr) {
  if (e.sqlOffset() < 0) return e;
  const int start = static_cast<int>(kResultsWhere.size() + std::string(" WHERE (").size());
  const int at = e.sqlOffset() - start;
  const std::string reason = at >= 0 && at < static_cast<int>(where_expr.size())
                                 ? e.sqlMessage() + " (at '" + where_expr.substr(static_cast<size_t>(at)) + "')"
                                 : std::string("incomplete condition (a syntax error at its end)");
  return ResultsDatabaseError(db_path + ": option '--where' '" + where_expr + "': " + reason +
                                  ": expected an SQL condition on the results view's columns, e.g. \"fell = 0 AND kp > 5\"",
                              e.sqliteCode(), e.sqlMessage(), e.sqlOffset());
}

}  // namespace

int runQueryCommand(const std::string& db_path, const std::string& sql, const std::string& format, double timeout_s) {
  try {
    requireWallClockSeconds("--timeout", timeout_s);
    if (format != "table" && format != "csv" && format != "json")
      throw std::invalid_argument("query format: " + format + " (expected table, csv or json)");
    const SqliteHeapLimit heap_limit(kMaxQuerySqliteHeapBytes);
    ResultsDatabase db = ResultsDatabase::openReadOnly(db_path);
    const QueryDeadline deadline(db_path, timeout_s);
    StdoutWriter out(deadline);
    if (format == "table") {
      // Aligned columns need every width first: the rows are held, up to kMaxQueryTableBytes.
      QueryResult result;
      size_t held = 0;
      const auto over = [&](size_t bytes) {
        return ResultsDatabaseError(db_path + ": the result is over " + std::to_string(kMaxQueryTableBytes >> 20) +
                                    " MiB as an aligned table (at least " + std::to_string(bytes >> 20) +
                                    " MiB): use --csv or --json, which stream it");
      };
      db.forEachRow(
          sql, QueryScope::kReadOnly, queryLimits(deadline),
          [&](const std::vector<std::string>& columns) { result.columns = columns; },
          [&](std::vector<QueryCell>& row) {
            for (const QueryCell& cell : row) held += sizeof(QueryCell) + cell.text.size();
            if (held > kMaxQueryTableBytes) throw over(held);
            result.rows.push_back(std::move(row));
          });
      roundMetricColumns(db, result);  // metrics at their unit's decimals (ValueFormat.h)
      const std::vector<size_t> width = columnWidths(result);
      if (const size_t bytes = tableBytes(result, width); bytes > kMaxQueryTableBytes) throw over(bytes);
      emitTable(result, width, [&](const std::string& line) {
        out.write(line);
        deadline.check();
      });
    } else {
      // Streamed: each row written as it is stepped; the JSON array's brackets around them.
      std::vector<std::string> names;
      std::string line;
      int64_t rows = 0;
      db.forEachRow(
          sql, QueryScope::kReadOnly, queryLimits(deadline),
          [&](const std::vector<std::string>& columns) {
            names = columns;
            if (format == "csv") {
              appendCsvHeader(line, names);
              out.write(line);
            }
          },
          [&](std::vector<QueryCell>& row) {
            line.clear();
            if (format == "csv") {
              appendCsvRow(line, row);
            } else {
              line += rows == 0 ? "[\n" : ",\n";
              appendJsonRow(line, names, row);
            }
            ++rows;
            out.write(line);
          });
      if (format == "json") out.write(rows == 0 ? "[]\n" : "\n]\n");
    }
    out.flush();
    return 0;
  } catch (const std::exception& e) {
    return fail(e);
  }
}

int runExportCommand(const std::string& db_path, const std::string& csv_path, const std::string& where_expr,
                     double timeout_s) {
  try {
    requireWallClockSeconds("--timeout", timeout_s);
    refuseDatabaseTarget(db_path, csv_path);
    const SqliteHeapLimit heap_limit(kMaxQuerySqliteHeapBytes);
    ResultsDatabase db = ResultsDatabase::openReadOnly(db_path);
    // The condition may read the results view only (the authorizer refuses anything else), so
    // text that closes the parenthesis and appends a UNION can at most select results rows.
    const std::string sql =
        kResultsWhere + (where_expr.empty() ? std::string() : " WHERE (" + where_expr + "\n)") + " ORDER BY run_id";
    const QueryDeadline deadline(db_path, timeout_s);
    // Streamed into the output (a temporary file renamed over the target at commit: whole or
    // nothing), each row as it is stepped.
    std::optional<OutputFile> out;
    std::string line;
    size_t rows = 0, columns = 0;
    try {
      db.forEachRow(
          sql, QueryScope::kResultsView, queryLimits(deadline),
          [&](const std::vector<std::string>& names) {
            out.emplace(csv_path, OutputOptions{.create_folders = true});
            columns = names.size();
            appendCsvHeader(line, names);
            out->write(line);
          },
          [&](std::vector<QueryCell>& row) {
            line.clear();
            appendCsvRow(line, row);
            out->write(line);
            ++rows;
          });
    } catch (const ResultsDatabaseError& e) {
      throw whereError(e, db_path, where_expr);
    }
    out->commit();
    std::fprintf(printoutStream({csv_path}), "%s: %zu runs, %zu columns\n", outputName(csv_path).c_str(), rows, columns);
    return 0;
  } catch (const std::exception& e) {
    return fail(e);
  }
}

int runRunsCommand(const std::string& db_path) {
  try {
    ResultsDatabase db = ResultsDatabase::openReadOnly(db_path);
    const QueryResult experiments = db.query(
        "SELECT id, name, file_path, file_hash, created_at, git_commit, git_dirty FROM experiments ORDER BY id");
    if (experiments.rows.empty()) std::cout << db_path << ": no experiments\n";
    const std::string dcm = columnOf(db, "metric", "dcm_error_rms_m");
    const std::string fell = columnOf(db, "metric", "fell");
    for (const auto& e : experiments.rows) {
      const std::string& id = e[0].text;
      const std::string dirty = e[6].type == QueryCell::Type::kNull ? " (dirty: unknown)" : e[6].text == "1" ? " (dirty)" : "";
      std::cout << "experiment " << e[1].text << " (id " << id << ", " << e[2].text << ", sha256 " << e[3].text.substr(0, 12)
                << ", first sweep " << e[4].text << ", git " << e[5].text.substr(0, 12) << dirty << ")\n";
      const std::map<std::string, int> counts = db.statusCounts(std::stoll(id));
      int total = 0;
      for (const auto& [status, count] : counts) total += count;
      std::cout << "  runs: " << total << " (done " << counts.at("done") << ", running " << counts.at("running")
                << ", error " << counts.at("error") << ", interrupted " << counts.at("interrupted") << ", queued "
                << counts.at("queued") << ")\n";
      const std::string runs_of_experiment = "SELECT id FROM runs WHERE experiment_id = " + id;
      printAxes(db, runs_of_experiment, fell);
      printErrors(db, id);
      printStaleRuns(db, id);
      printProvenanceGroups(db, id);
      if (dcm.empty() || fell.empty()) {
        std::cout << "  no done run with fell = 0\n";
        continue;
      }
      const QueryResult varying = db.query(
          "SELECT column_name FROM result_columns WHERE source = 'parameter' AND key IN (SELECT p.key FROM parameters p"
          " WHERE p.run_id IN (" + runs_of_experiment + ") GROUP BY p.key HAVING COUNT(DISTINCT p.value_text) > 1)"
          " ORDER BY position");
      std::string columns = "run_id, seed";
      for (const auto& row : varying.rows) columns += ", " + sqlIdentifier(row[0].text);
      columns += ", " + sqlIdentifier(dcm);
      QueryResult best = db.query("SELECT " + columns + " FROM results WHERE status = 'done' AND " +
                                        sqlIdentifier(fell) + " = 0 AND " + sqlIdentifier(dcm) +
                                        " IS NOT NULL AND run_id IN (" + runs_of_experiment + ") ORDER BY " +
                                        sqlIdentifier(dcm) + ", run_id LIMIT 5");
      if (best.rows.empty()) {
        std::cout << "  no done run with fell = 0\n";
        continue;
      }
      roundMetricColumns(db, best);
      std::cout << "  best " << best.rows.size() << " by " << dcm << " among fell = 0:\n"
                << indented(formatTable(best), "    ");
    }
    return 0;
  } catch (const std::exception& e) {
    return fail(e);
  }
}

}  // namespace stairlab
