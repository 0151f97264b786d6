// `stairlab plot`: PNG figures of control traces (CSV from `stairlab run --trace`) in the style of
// the paper's Figs. 4-6, drawn by runner/plot/plot_traces.py with Debian's python3-matplotlib. The C++
// side checks each trace's header against the trace field list (runner/sim/TraceRow.h), finds the
// script and the interpreter and runs it, so the tool builds without Python.
#pragma once

#include <string>
#include <vector>

namespace stairlab {

// Runs /usr/bin/python3 <dataRoot()>/runner/plot/plot_traces.py on `traces` (paths to CSV
// files), writing into `out_dir` (created if missing): <stem>-dcm.png and <stem>-zmp.png per
// trace, and compare-dcm-zmp.png when there are two or more traces. `labels` is a comma-separated
// title per trace ("" = file stems). The script is executed directly (fork/execv, no shell).
// Returns the script's exit status (0 ok, 2 bad input), 2 with a one-line message on stderr when
// there is no trace, a file is not a trace (traceHeaderProblem), or there is no script, python3 or
// matplotlib, and 128 + signal number if the script is killed.
// "" when `path`'s header holds every column of the trace field list (other columns may follow;
// a format-1 trace's old names count as their new ones: runner/common/TraceFormat.h), else one
// line naming the file and what is wrong (missing, empty, not a trace, a newer format).
std::string traceHeaderProblem(const std::string& path);

int runPlotCommand(const std::vector<std::string>& traces, const std::string& out_dir,
                   const std::string& labels);

}  // namespace stairlab
