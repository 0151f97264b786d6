#include "runner/replay/TraceTable.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "runner/common/TraceFormat.h"

namespace stairlab {
namespace {

std::vector<std::string> splitLine(const std::string& line) {
  std::vector<std::string> fields;
  size_t begin = 0;
  while (true) {
    const size_t end = line.find(',', begin);
    fields.push_back(line.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  return fields;
}

// The longest line a trace may have: a row of every column is a few kB. A file without line ends
// (a copy of /dev/zero, or /dev/zero itself) is refused at this length, not read whole.
constexpr size_t kMaxLineBytes = size_t{1} << 20;

// std::getline with a bound: false at the end of the file with nothing read.
bool readLine(std::istream& in, std::string& line, const std::string& path, int line_number) {
  line.clear();
  for (int c; (c = in.get()) != std::char_traits<char>::eof();) {
    if (c == '\n') return true;
    line.push_back(static_cast<char>(c));
    if (line.size() > kMaxLineBytes)
      throw std::runtime_error(path + ": line " + std::to_string(line_number) + ": longer than " +
                               std::to_string(kMaxLineBytes) + " bytes (expected a trace CSV of `stairlab run --trace`)");
  }
  return !line.empty();
}

}  // namespace

int TraceTable::columnIndex(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

const std::vector<double>& TraceTable::column(const std::string& name) const {
  const int i = columnIndex(name);
  if (i < 0)
    throw std::runtime_error(source + ": trace lacks column '" + name +
                             "' (expected a trace of `stairlab run --trace` of this version)");
  return values[i];
}

TraceTable readTraceTable(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open trace (no such file or not readable)");
  TraceTable t;
  t.source = path;
  std::string line;
  if (!readLine(in, line, path, 1) || line.empty())
    throw std::runtime_error(path + ": empty file, expected a trace CSV of `stairlab run --trace`");
  if (line.back() == '\r') line.pop_back();
  t.format = traceFormatOf(line);
  if (t.format < 1 || t.format > kTraceFormat)
    throw std::runtime_error(path + ": '" + line + "': expected trace format 1 to " + std::to_string(kTraceFormat) +
                             " (a trace of a newer stairlab?)");
  int line_number = 1;  // of `line`
  if (t.format > 1) {
    if (!readLine(in, line, path, 2) || line.empty())
      throw std::runtime_error(path + ": no header after the format line, expected a trace CSV of `stairlab run --trace`");
    if (line.back() == '\r') line.pop_back();
    line_number = 2;
  }
  t.columns = splitLine(line);
  for (auto& name : t.columns) name = currentTraceColumn(name, t.format);
  const int phase = t.columnIndex("phase");
  if (phase < 0 || t.columnIndex("time_s") < 0)
    throw std::runtime_error(path + ": not a trace of `stairlab run --trace` (no time_s and phase columns)");
  t.values.assign(t.columns.size(), {});
  for (int row = line_number; readLine(in, line, path, row + 1); ++row) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> fields = splitLine(line);
    if (fields.size() != t.columns.size())
      throw std::runtime_error(path + ": line " + std::to_string(row + 1) + ": expected " + std::to_string(t.columns.size()) +
                               " fields, got " + std::to_string(fields.size()));
    for (size_t c = 0; c < fields.size(); ++c) {
      if (static_cast<int>(c) == phase) {
        t.phases.push_back(fields[c]);
        t.values[c].push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      double value = 0.0;
      const char* first = fields[c].data();
      const char* last = first + fields[c].size();
      const auto [end, error] = std::from_chars(first, last, value);
      if (error != std::errc() || end != last)
        throw std::runtime_error(path + ": line " + std::to_string(row + 1) + ", column '" + t.columns[c] +
                                 "': expected a number, got '" + fields[c] + "'");
      t.values[c].push_back(value);
    }
  }
  if (t.phases.empty()) throw std::runtime_error(path + ": the trace has a header but no rows");
  return t;
}

}  // namespace stairlab
