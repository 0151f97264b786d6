// `stairlab filmstrip TRACE.csv --out FILE.png [--frames N]`: a side view of the climb as a strip
// of frames, robot silhouettes (its collision shapes projected on the x-z plane, at the same
// ground-truth poses as the replay) over the staircase profile; also written as SVG.
#pragma once

#include <string>
#include <vector>

namespace stairlab {

struct FilmstripOptions {
  std::string trace_path;
  std::string out_path;       // PNG
  std::string svg_path;       // empty: out_path with ".svg" for ".png"
  std::string run_json_path;  // empty: the JSON beside the trace (runJsonBesideTrace)
  int frames = 0;             // 0: one frame per footstep-plan step, plus the fall
};

// Pixel size of one frame of the PNG.
inline constexpr int kFilmstripFrameWidth_px = 200;
inline constexpr int kFilmstripFrameHeight_px = 300;

struct FilmstripResult {
  std::vector<double> times_s;  // of the frames, left to right
  std::string png_path, svg_path;
};

// Throws std::runtime_error naming the file and the problem; StorageError when writing fails.
FilmstripResult writeFilmstrip(const FilmstripOptions& options);

int runFilmstripCommand(const FilmstripOptions& options);

}  // namespace stairlab
