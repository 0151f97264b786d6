// `stairlab replay TRACE.csv --out FILE.html`: one self-contained HTML page (three.js inlined, no
// network) playing a run back in 3-D: collision geometry at the ground-truth poses, staircase,
// contact forces, DCM and ZMP, support polygon, phase, step and the fall.
#pragma once

#include <string>

namespace stairlab {

struct ReplayOptions {
  std::string trace_path;
  std::string out_path;
  std::string run_json_path;  // empty: the JSON beside the trace (runJsonBesideTrace)
  double rate_hz = 50.0;      // frames per second of trace time kept in the page
};

// Where the page's 3-D library comes from (Debian's libjs-three).
inline constexpr const char* kThreeJsPath = "/usr/share/javascript/three/three.min.js";

int runReplayCommand(const ReplayOptions& options);

// The page's text (what runReplayCommand writes). Throws std::runtime_error naming the file and
// the problem when an input cannot be read.
std::string replayHtml(const ReplayOptions& options);

}  // namespace stairlab
