#include "runner/store/SqliteHeapLimit.h"

#include <sqlite3.h>

namespace stairlab {

SqliteHeapLimit::SqliteHeapLimit(size_t bytes) : previous_(sqlite3_hard_heap_limit64(-1)) {
  if (previous_ == 0 || previous_ > static_cast<sqlite3_int64>(bytes)) sqlite3_hard_heap_limit64(static_cast<sqlite3_int64>(bytes));
}

SqliteHeapLimit::~SqliteHeapLimit() { sqlite3_hard_heap_limit64(previous_); }

}  // namespace stairlab
