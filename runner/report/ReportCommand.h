// `stairlab report DB --out DIR`: what a results database says about the paper's tuning and
// claims (issue 10 §2), as DIR/report.md, one self-contained DIR/report.html (plots embedded),
// DIR/report.json (the figures) and DIR/plots/*.png + *.svg. The C++ side checks the database
// (read-only, a stairlab file), writes DIR/paper-tuning.json (every config key's default: the
// paper's values, from the field lists) and DIR/outputs.json (the metrics' names, units and
// meanings: the "metrics" array of `stairlab outputs --json`), and runs
// runner/report/render_report.py, which computes
// the statistics and draws the plots with Debian's python3-matplotlib (its modules beside it:
// report_data, report_statistics, report_analysis, report_plots, report_document).
#pragma once

#include <string>

namespace stairlab {

struct ReportOptions {
  std::string db_path;
  std::string out_dir;
  std::string experiment;  // report this experiment's runs only; empty = every run (one study)
};

// Exit status: 0 done (an empty or one-run database gives a report that says so), 2 bad input
// (no such database, not a stairlab file, no such experiment in it, DIR is a file, no
// python3-matplotlib), 3 DIR cannot be written. A database of several experiments read without
// `experiment` is reported as one study, and the report says so.
int runReportCommand(const ReportOptions& options);

}  // namespace stairlab
