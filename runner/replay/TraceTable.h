// A trace CSV of `stairlab run --trace` read back for replay: the numeric columns by name and the
// gait phase of each row. Only what replay needs is checked: the columns it reads must be there.
#pragma once

#include <string>
#include <vector>

namespace stairlab {

struct TraceTable {
  std::string source;                // file path, for error messages
  std::vector<std::string> columns;  // header, in file order
  std::vector<std::vector<double>> values;  // values[column][row]; NaN for a text column
  std::vector<std::string> phases;   // the "phase" column, one per row

  int rows() const { return static_cast<int>(phases.size()); }
  // Index of a column or -1.
  int columnIndex(const std::string& name) const;
  // The values of a column; throws std::runtime_error "<source>: trace lacks column '<name>' ...".
  const std::vector<double>& column(const std::string& name) const;
};

// Reads a trace file. Throws std::runtime_error with one line naming the file and the problem
// (missing file, empty, no phase column, a row with the wrong number of fields or a bad number).
TraceTable readTraceTable(const std::string& path);

}  // namespace stairlab
