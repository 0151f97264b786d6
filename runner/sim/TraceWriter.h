// The closed loop's trace CSV, written from the TraceRow field list: a first line naming the format
// (kTraceFormatLine, runner/common/TraceFormat.h), the header naming every field (`tau_` once per
// joint), then one row per control cycle. It is an OutputFile
// (runner/common/OutputFile.h): a file is written beside its target under a temporary name and
// renamed by commit(); without commit() (an error, an exception) the temporary file is removed
// and the target left as it was; "-" is stdout, a device or FIFO is written through.
#pragma once

#include <string>
#include <vector>

#include "runner/common/OutputFile.h"
#include "runner/sim/TraceRow.h"

namespace stairlab {

class TraceWriter {
 public:
  // Throws StorageError ("<path>: cannot write trace: <reason>") when the file cannot be
  // created.
  TraceWriter(const std::string& path, const std::vector<std::string>& joint_names);

  // Appends one row; allocates nothing.
  void write(const TraceRow& row);
  // Flushes, closes and renames the file to its target; throws StorageError on failure (any
  // write that failed since the header included).
  void commit();

  // The CSV header (the column names, the line after the format line) of a trace with these
  // joints, without the line end.
  static std::string header(const std::vector<std::string>& joint_names);

 private:
  OutputFile out_;
};

}  // namespace stairlab
