// SQLite's memory held to a limit while the object lives (sqlite3_hard_heap_limit64): past it
// SQLite's allocations fail with SQLITE_NOMEM (out of memory, exit 3), so one statement building a
// huge value cannot take the process's memory. `query` and `export` hold it (QueryCommands.h); so
// does the SQL-guard fuzz target, lower, under libFuzzer's RSS limit.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stairlab {

class SqliteHeapLimit {
 public:
  // Lowers the limit to `bytes` (a lower limit already set is kept); the destructor restores it.
  explicit SqliteHeapLimit(size_t bytes);
  ~SqliteHeapLimit();
  SqliteHeapLimit(const SqliteHeapLimit&) = delete;
  SqliteHeapLimit& operator=(const SqliteHeapLimit&) = delete;

 private:
  int64_t previous_;
};

}  // namespace stairlab
