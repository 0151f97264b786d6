// A trace CSV of `stairlab run --trace` read back for replay: the numeric columns by name and the
// gait phase of each row. Only what replay needs is checked: the columns it reads must be there.
// Both trace formats load (runner/common/TraceFormat.h): a format-1 trace's columns get their
// current names, so readers ask for "root_x_m" whatever the file's age.
#pragma once

#include <string>
#include <vector>

namespace stairlab {

struct TraceTable {
  std::string source;                // file path, for error messages
  int format = 0;                    // the file's trace format (1 or kTraceFormat)
  std::vector<std::string> columns;  // header in file order, current names (format 1's renamed)
  std::vector<std::vector<double>> values;  // values[column][row]; NaN for a text column
  std::vector<std::string> phases;   // the "phase" column, one per row

  int rows() const { return static_cast<int>(phases.size()); }
  // Index of a column or -1.
  int columnIndex(const std::string& name) const;
  // The values of a column; throws std::runtime_error "<source>: trace lacks column '<name>' ...".
  const std::vector<double>& column(const std::string& name) const;
};

// Reads a trace file. Throws std::runtime_error with one line naming the file and the problem
// (missing file, empty, a newer format, no phase column, a row with the wrong number of fields or a
// bad number).
TraceTable readTraceTable(const std::string& path);

}  // namespace stairlab
