// The versions of the trace CSV (`stairlab run --trace`) and the one list of the columns renamed
// between them, so that every C++ reader (replay, filmstrip, plot's check) reads old traces too.
// (Python's list is runner/plot/trace_format.py; the two must agree: test_output_fields checks.)
//
//   format 1 (until issue 19): no first line; 24 columns without a unit suffix (dcm_x, root_roll).
//   format 2: a first line "# stairlab trace format 2", then the header; every scalar column
//             carries its unit (dcm_x_m, root_roll_rad) as the field list (runner/sim/TraceRow.h)
//             names it; the per-joint families keep the paper's symbols tau_<JOINT>, q_<JOINT>.
// A reader takes a file without the first line as format 1 and renames its columns with
// currentTraceColumn; a format above kTraceFormat is refused (written by a newer stairlab).
#pragma once

#include <string>
#include <string_view>
#include <utility>

namespace stairlab {

constexpr int kTraceFormat = 2;
// The first line of a trace, without its line end; its version is the last word.
constexpr const char* kTraceFormatLine = "# stairlab trace format 2";
constexpr std::string_view kTraceFormatPrefix = "# stairlab trace format ";

// Format 1's names of the columns format 2 renamed: {old, new}.
inline constexpr std::pair<const char*, const char*> kTraceColumnsRenamedInFormat2[] = {
    {"dcm_ref_x", "dcm_ref_x_m"},  {"dcm_ref_y", "dcm_ref_y_m"},  {"dcm_x", "dcm_x_m"},
    {"dcm_y", "dcm_y_m"},          {"zmp_ref_x", "zmp_ref_x_m"},  {"zmp_ref_y", "zmp_ref_y_m"},
    {"zmp_cmd_x", "zmp_cmd_x_m"},  {"zmp_cmd_y", "zmp_cmd_y_m"},  {"zmp_qp_x", "zmp_qp_x_m"},
    {"zmp_qp_y", "zmp_qp_y_m"},    {"zmp_x", "zmp_x_m"},          {"zmp_y", "zmp_y_m"},
    {"com_ref_x", "com_ref_x_m"},  {"com_ref_y", "com_ref_y_m"},  {"com_ref_z", "com_ref_z_m"},
    {"com_x", "com_x_m"},          {"com_y", "com_y_m"},          {"com_z", "com_z_m"},
    {"root_x", "root_x_m"},        {"root_y", "root_y_m"},        {"root_z", "root_z_m"},
    {"root_roll", "root_roll_rad"}, {"root_pitch", "root_pitch_rad"}, {"root_yaw", "root_yaw_rad"},
};

// The current name of column `name` of a trace of format `format` (1 or kTraceFormat).
inline std::string currentTraceColumn(const std::string& name, int format) {
  if (format < 2)
    for (const auto& [old_name, new_name] : kTraceColumnsRenamedInFormat2)
      if (name == old_name) return new_name;
  return name;
}

// The format a trace's first line declares: kTraceFormat's line gives 2, a line that is no format
// line gives 1 (the header of a format-1 trace), a format line with another number gives that
// number (0 when it is no number); `line` without its line end.
inline int traceFormatOf(std::string_view line) {
  if (line.substr(0, kTraceFormatPrefix.size()) != kTraceFormatPrefix) return 1;
  const std::string_view number = line.substr(kTraceFormatPrefix.size());
  int format = 0;
  for (const char c : number) {
    if (c < '0' || c > '9' || format > 100000) return 0;
    format = format * 10 + (c - '0');
  }
  return number.empty() ? 0 : format;
}

}  // namespace stairlab
