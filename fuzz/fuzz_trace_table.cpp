// libFuzzer target: the trace reader of replay and filmstrip (runner/replay/TraceTable.h,
// readTraceTable) on an arbitrary file. Contract: a table whose every column has one value per
// row, or std::runtime_error with a message.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "fuzz/FuzzSupport.h"
#include "runner/replay/TraceTable.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace stairlab;
  const std::string path = stairlab::fuzz::writeScratchFile("trace.csv", fuzz::bytesOf(data, size));
  TraceTable table;
  if (!fuzz::expectOnly<std::runtime_error>([&] { table = readTraceTable(path); })) return 0;
  if (table.values.size() != table.columns.size()) fuzz::contractBroken("trace table", "values per column");
  for (const auto& column : table.values)
    if (static_cast<int>(column.size()) != table.rows()) fuzz::contractBroken("trace table", "a column's row count");
  for (const char* name : {"time_s", "root_x_m", "dcm_x_m"}) {
    const int i = table.columnIndex(name);
    const bool found = fuzz::expectOnly<std::runtime_error>([&] { (void)table.column(name); });
    if (found != (i >= 0)) fuzz::contractBroken("trace table", "column() and columnIndex() disagree");
  }
  return 0;
}
