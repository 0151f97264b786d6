#include "runner/plot/PlotCommand.h"
#include "runner/common/DataRoot.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <type_traits>

#include "runner/common/ChildProcess.h"
#include "runner/common/TraceFormat.h"
#include "runner/sim/TraceRow.h"

namespace stairlab {
namespace {

const std::string kScript = dataPath("runner/plot/plot_traces.py");

}  // namespace

std::string traceHeaderProblem(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open trace (no such file or not readable)";
  constexpr std::streamsize kMaxHeaderBytes = 1 << 20;
  const auto readLine = [&] {
    std::string line;
    for (char c; line.size() < kMaxHeaderBytes && in.get(c) && c != '\n';) line += c;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return line;
  };
  std::string header = readLine();
  if (header.empty()) return path + ": empty file, expected a trace CSV of `stairlab run --trace`";
  const int format = traceFormatOf(header);
  if (format < 1 || format > kTraceFormat)
    return path + ": '" + header + "': expected trace format 1 to " + std::to_string(kTraceFormat) +
           " (a trace of a newer stairlab?)";
  if (format > 1) header = readLine();
  std::set<std::string> present;
  for (size_t begin = 0; begin <= header.size();) {
    const size_t end = std::min(header.find(',', begin), header.size());
    present.insert(currentTraceColumn(header.substr(begin, end - begin), format));
    begin = end + 1;
  }
  std::vector<std::string> missing;
  for (const std::string& key : scalarTraceColumns())
    if (!present.contains(key)) missing.push_back(key);
  if (missing.empty()) return {};
  std::string list;
  for (size_t i = 0; i < missing.size() && i < 4; ++i) list += (i ? ", " : "") + missing[i];
  if (missing.size() > 4) list += ", ...";
  return path + ": not a trace of `stairlab run --trace` (its header lacks " + std::to_string(missing.size()) +
         " of the trace columns: " + list + ")";
}

int runPlotCommand(const std::vector<std::string>& traces, const std::string& out_dir,
                   const std::string& labels) {
  if (traces.empty()) {
    std::fprintf(stderr, "stairlab plot: no trace file given\n");
    return 2;
  }
  if (access(kScript.c_str(), R_OK) != 0) {
    std::fprintf(stderr, "stairlab plot: plotting script not found: %s\n", kScript.c_str());
    return 2;
  }
  const std::string python = pythonWithMatplotlib();
  if (python.empty()) {
    std::fprintf(stderr, "stairlab plot: python3-matplotlib is not installed: run scripts/install-deps.sh\n");
    return 2;
  }
  for (const auto& trace : traces)
    if (const std::string problem = traceHeaderProblem(trace); !problem.empty()) {
      std::fprintf(stderr, "stairlab plot: %s\n", problem.c_str());
      return 2;
    }
  // Options first, then "--": a trace path starting with '-' is still read as a path.
  std::vector<std::string> argv = {python, kScript, "--out", out_dir};
  if (!labels.empty()) {
    argv.push_back("--labels");
    argv.push_back(labels);
  }
  argv.push_back("--");
  argv.insert(argv.end(), traces.begin(), traces.end());
  return runChildProcess(argv, false, "stairlab plot");
}

}  // namespace stairlab
