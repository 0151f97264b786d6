// The sweep's progress line on stderr: on a terminal one line redrawn at most 4 times a second,
// with each distinct failure reason printed once above it; otherwise one line per finished run.
#pragma once

#include <chrono>
#include <set>
#include <string>

#include "runner/sweep/SweepCommand.h"

namespace stairlab {

class SweepProgress {
 public:
  SweepProgress();

  // Plain mode: one line per finished run (with `what`); terminal: the line is redrawn. The total
  // is s.total (a streamed sweep lowers it as repeated configs are found).
  void update(const SweepSummary& s, int running, int waiting, const std::string& what, bool force = false);
  // A failed run: its reason, printed once per distinct text on a terminal.
  void failed(const SweepSummary& s, int running, int waiting, const std::string& description, const std::string& reason);
  void started();
  void runFinished() { ++runs_finished_; }
  // Terminal: the final counts, then a newline under the line.
  void end(const SweepSummary& s);

 private:
  using Clock = std::chrono::steady_clock;
  bool tty_;
  bool started_ = false, drawn_ = false;
  int runs_finished_ = 0;
  Clock::time_point first_start_, last_draw_;
  std::set<std::string> reasons_shown_;
};

// "fell (base_tilt at 2.24 s)" for a `stairlab run --json` result whose metrics say it fell, else
// "done": a fall is a result, and the progress line says which it was.
std::string runOutcomeText(const std::string& run_json);

}  // namespace stairlab
