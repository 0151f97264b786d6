// `stairlab rerun DB RUN_ID [--trace FILE] [--plots DIR] [--replay FILE.html]`: runs again exactly the resolved config a
// results database stored for one run (from the database alone: the experiment file may have
// changed or gone), then compares its metrics with the stored ones bit for bit (timing metrics
// apart: they measure the machine) and says which provenance changed since: commit, binary, and
// the SHA-256 of each file the run read (URDF, half-sitting, scene file).
#pragma once

#include <cstdint>
#include <string>

namespace stairlab {

struct RerunOptions {
  std::string db_path;
  int64_t run_id = 0;
  std::string trace_path;  // also write the time series here
  std::string plots_dir;   // also plot the trace here (the trace goes to DIR/run-ID-trace.csv without --trace)
  std::string replay_path; // also write the 3-D replay page here (trace and run JSON beside it without --trace)
};

// Exit code: 0 when every stored metric is reproduced bit for bit, 1 when some differ (listed with
// the changed provenance), 2 bad input (no such run, not done, a file it read is gone), 3 a trace
// or plot could not be written.
int runRerunCommand(const RerunOptions& options);

}  // namespace stairlab
