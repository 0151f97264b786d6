// `stairlab query`, `stairlab export` and `stairlab runs`: read-only views of a results database
// (see ResultsDatabase.h for the schema and the `results` view).
#pragma once

#include <cstddef>
#include <string>

#include "runner/store/ResultsDatabase.h"

namespace stairlab {

// Time limit of `query` and `export` unless --timeout says otherwise [s]: it covers the statement
// and the writing of its rows.
inline constexpr double kDefaultQueryTimeoutS = 60.0;
// The largest text or blob value `query` and `export` print; a longer one stops the command with
// a line naming its column (exit 2). A value built inside the query is held to 4 times this.
inline constexpr size_t kMaxQueryValueBytes = size_t{16} << 20;
// SQLite's memory during `query` and `export` (sqlite3_hard_heap_limit64): past it SQLite's
// allocations fail, and the command exits 3, out of memory. A row printed holds at most 4 times
// kMaxQueryValueBytes of text and blobs (exit 2 beyond).
inline constexpr size_t kMaxQuerySqliteHeapBytes = size_t{512} << 20;
// The largest aligned table `query` prints (its rows are held to size the columns); larger: exit
// 2 with a line suggesting --csv or --json, which stream and have no such limit.
inline constexpr size_t kMaxQueryTableBytes = size_t{128} << 20;

// A query result as text. "table": aligned columns (widths from the data, numbers right-aligned,
// NULL empty) under a header and a dash rule (`query` and `runs` first round metric columns to their
// unit's decimals: ValueFormat.h); "csv": RFC 4180 quoting, header line, LF line ends,
// NULL empty; "json": an array of objects, numbers as numbers, NULL as null. Throws
// std::invalid_argument for another format.
std::string formatQueryResult(const QueryResult& result, const std::string& format);

// Each command prints its output on stdout and returns the exit code: 0, or 2 with one line
// "stairlab: ..." on stderr (bad database, SQL error with SQLite's message, refused statement, a
// time limit that is no positive finite number of seconds up to a week, the time limit reached, a
// value, row or table over the limits above), 3 when the file system or the CSV's write failed
// or memory ran out (SQLite's heap limit above included). The database is opened read-only (immutable on a read-only file system).
// `query` runs one read-only statement (no ATTACH, VACUUM INTO, PRAGMA writes); `export --where` is
// a condition over the results view, which is all it may read. Both stop after timeout_s seconds
// of stepping and writing. `query --csv`/`--json` and `export` write each row as it is stepped
// (no whole result in memory; a stop part-way leaves the rows before it on stdout, and no file for
// `export`); the table holds its rows to align them.
// `export` refuses a target that is the database, one of its -wal/-shm/-journal files or any
// SQLite file, and writes it as runner/common/OutputFile.h says ("-": stdout, the summary line
// then on stderr; a device or FIFO written through; a file or a link's target replaced whole).
int runQueryCommand(const std::string& db_path, const std::string& sql, const std::string& format,
                    double timeout_s = kDefaultQueryTimeoutS);
int runExportCommand(const std::string& db_path, const std::string& csv_path, const std::string& where_expr,
                     double timeout_s = kDefaultQueryTimeoutS);
// Per experiment: file, hash, provenance, run counts by status, the axes (parameters that vary)
// with done and fallen runs per value, the distinct errors with counts, stale `running` rows (the
// claimer is gone: a sweep reclaims them), the provenance groups when runs differ in commit,
// binary or model files, and the 5 done runs with fell = 0 of lowest dcm_error_rms_m with the
// parameters that vary across the experiment's runs.
int runRunsCommand(const std::string& db_path);

}  // namespace stairlab
