// `stairlab plot` (runner/plot/PlotCommand.h): synthetic traces with every column of a real one become
// real PNG figures through runner/plot/plot_traces.py, and bad input gives a non-zero status.
// Needs /usr/bin/python3 with python3-matplotlib (scripts/install-deps.sh).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "runner/common/TraceFormat.h"
#include "runner/plot/PlotCommand.h"
#include "runner/sim/TraceWriter.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

// A figure of several hundred samples with shading, legends and labels at 100 dpi compresses
// to well over 100 kB; an empty or failed canvas of the same size is a few kB. 10 kB separates them.
constexpr std::uintmax_t kMinPngBytes = 10 * 1024;

const std::vector<std::string> kJoints = {
    "R_HIP_Y", "R_HIP_R", "R_HIP_P", "R_KNEE_P", "R_ANKLE_P", "R_ANKLE_R", "L_HIP_Y", "L_HIP_R",
    "L_HIP_P", "L_KNEE_P", "L_ANKLE_P", "L_ANKLE_R", "CHEST_P", "CHEST_Y", "NECK_Y", "NECK_P",
    "R_SHOULDER_P", "R_SHOULDER_R", "R_SHOULDER_Y", "R_ELBOW_P", "R_WRIST_Y", "R_WRIST_P",
    "R_WRIST_R", "L_SHOULDER_P", "L_SHOULDER_R", "L_SHOULDER_Y", "L_ELBOW_P", "L_WRIST_Y",
    "L_WRIST_P", "L_WRIST_R"};

// The columns of `stairlab run --trace`, in its order: from the trace field list.
std::vector<std::string> traceColumns() {
  std::vector<std::string> c;
  std::stringstream header(TraceWriter::header(kJoints));
  for (std::string column; std::getline(header, column, ',');) c.push_back(column);
  return c;
}

// The name format 1 gave a column (its current name when format 2 kept it).
std::string formatOneName(const std::string& column) {
  for (const auto& [old_name, new_name] : kTraceColumnsRenamedInFormat2)
    if (column == new_name) return old_name;
  return column;
}

// A fresh directory per test so files never collide between tests or runs.
fs::path scratchDir() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(testing::TempDir()) / ("stairlab_plot_" + std::to_string(::getpid())) / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Writes a 2 s walk at 200 Hz (400 rows): double support, two single-support steps with a double
// support between, final double support. References are smooth; measurements add a bias and
// seeded noise. Every trace column is present, plus one column the plotter does not know (traces
// may grow), except `drop` (a column after `phase`) which is left out. `format` 1 writes what
// stairlab wrote before trace format 2: no format line, the old column names, the same numbers.
fs::path writeTrace(const fs::path& path, const std::string& drop = "", int format = kTraceFormat) {
  std::vector<std::string> columns = traceColumns();
  columns.push_back("future_column");
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.004);
  std::ofstream out(path);
  std::string header;
  for (const auto& c : columns)
    if (c != drop) header += (header.empty() ? "" : ",") + (format < 2 ? formatOneName(c) : c);
  if (format >= 2) out << kTraceFormatLine << "\n";
  out << header << "\n";
  for (int i = 0; i < 400; ++i) {
    const double t = 0.005 * i;
    const char* phase = t < 0.3   ? "initial_double_support"
                        : t < 1.0 ? "single_support"
                        : t < 1.1 ? "double_support"
                        : t < 1.8 ? "single_support"
                                  : "final_double_support";
    const int step = t < 0.3 ? 0 : t < 1.1 ? 1 : 2;
    const double x_ref = 0.12 * t, y_ref = 0.08 * std::sin(std::numbers::pi * t);
    std::ostringstream row;
    row << t << "," << phase;
    for (const auto& c : columns) {
      if (c == "time_s" || c == "phase") continue;
      double v = 0.0;
      if (c == "step") v = step;
      else if (c == "zmp_valid") v = i < 10 ? 0.0 : 1.0;
      else if (c.ends_with("_x_m")) v = x_ref + (c.find("ref") == std::string::npos ? 0.01 + noise(rng) : 0.0);
      else if (c.ends_with("_y_m")) v = y_ref + (c.find("ref") == std::string::npos ? noise(rng) : 0.0);
      else if (c.ends_with("_z_m")) v = 0.78;
      else if (c.ends_with("_n")) v = 190.0 + 40.0 * std::sin(3.0 * t);
      else v = 10.0 * std::cos(2.0 * t);
      if (c != drop) row << "," << v;
    }
    out << row.str() << "\n";
  }
  return path;
}

// Size and signature of a PNG written by the plotter ("" if it is fine, else what is wrong).
std::string checkPng(const fs::path& path) {
  if (!fs::exists(path)) return path.string() + ": missing";
  if (fs::file_size(path) <= kMinPngBytes)
    return path.string() + ": only " + std::to_string(fs::file_size(path)) + " bytes";
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  in.read(head, 8);
  const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!std::equal(std::begin(signature), std::end(signature), reinterpret_cast<unsigned char*>(head)))
    return path.string() + ": no PNG signature";
  return "";
}

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(PlotCommand, WritesDcmAndZmpFiguresPerTrace) {
  const fs::path dir = scratchDir();
  const fs::path trace = writeTrace(dir / "walk.csv");
  ASSERT_EQ(runPlotCommand({trace.string()}, (dir / "out").string(), ""), 0);
  EXPECT_EQ(checkPng(dir / "out" / "walk-dcm.png"), "");
  EXPECT_EQ(checkPng(dir / "out" / "walk-zmp.png"), "");
  EXPECT_FALSE(fs::exists(dir / "out" / "compare-dcm-zmp.png")) << "comparison needs two traces";
}

TEST(PlotCommand, WritesComparisonFigureForTwoTraces) {
  const fs::path dir = scratchDir();
  const fs::path a = writeTrace(dir / "a.csv");
  const fs::path b = writeTrace(dir / "b.csv");
  ASSERT_EQ(runPlotCommand({a.string(), b.string()}, (dir / "out").string(), "A_com = 0,A_com > 0"), 0);
  for (const char* name : {"a-dcm.png", "a-zmp.png", "b-dcm.png", "b-zmp.png", "compare-dcm-zmp.png"})
    EXPECT_EQ(checkPng(dir / "out" / name), "");
}

TEST(PlotCommand, SameTraceGivesIdenticalBytes) {
  const fs::path dir = scratchDir();
  const fs::path trace = writeTrace(dir / "walk.csv");
  ASSERT_EQ(runPlotCommand({trace.string()}, (dir / "one").string(), ""), 0);
  ASSERT_EQ(runPlotCommand({trace.string()}, (dir / "two").string(), ""), 0);
  for (const char* name : {"walk-dcm.png", "walk-zmp.png"}) {
    const std::string one = readBytes(dir / "one" / name);
    EXPECT_FALSE(one.empty()) << name;
    EXPECT_TRUE(one == readBytes(dir / "two" / name)) << name << " differs between two runs";
  }
}

// A trace of format 1 (before the unit suffixes: no format line, dcm_x, zmp_qp_x, ...) passes the
// header check and plots the same figures, byte for byte, as the same numbers in format 2.
TEST(PlotCommand, FormatOneTracePlotsLikeFormatTwo) {
  const fs::path dir = scratchDir();
  const fs::path old = writeTrace(dir / "walk.csv", "", 1);
  ASSERT_EQ(readBytes(old).rfind("time_s,phase,step,dcm_ref_x,dcm_ref_y,dcm_x,", 0), 0u);
  EXPECT_EQ(traceHeaderProblem(old.string()), "");
  ASSERT_EQ(runPlotCommand({old.string()}, (dir / "one").string(), ""), 0);
  fs::create_directories(dir / "new");
  const fs::path current = writeTrace(dir / "new" / "walk.csv");
  ASSERT_EQ(readBytes(current).rfind(std::string(kTraceFormatLine) + "\ntime_s,phase,step,dcm_ref_x_m,", 0), 0u);
  ASSERT_EQ(runPlotCommand({current.string()}, (dir / "two").string(), ""), 0);
  for (const char* name : {"walk-dcm.png", "walk-zmp.png"}) {
    EXPECT_EQ(checkPng(dir / "one" / name), "");
    EXPECT_TRUE(readBytes(dir / "one" / name) == readBytes(dir / "two" / name)) << name << " differs between the formats";
  }
}

// A format line with a number this stairlab does not know is refused in one line.
TEST(PlotCommand, NewerTraceFormatIsOneLine) {
  const fs::path dir = scratchDir();
  const fs::path trace = dir / "future.csv";
  std::ofstream(trace) << "# stairlab trace format 3\ntime_s,phase\n0,single_support\n";
  EXPECT_EQ(traceHeaderProblem(trace.string()),
            trace.string() + ": '# stairlab trace format 3': expected trace format 1 to 2 (a trace of a newer stairlab?)");
  EXPECT_EQ(runPlotCommand({trace.string()}, (dir / "out").string(), ""), 2);
}

TEST(PlotCommand, CsvMissingAColumnFails) {
  const fs::path dir = scratchDir();
  const fs::path trace = writeTrace(dir / "walk.csv", "zmp_qp_x_m");
  EXPECT_EQ(traceHeaderProblem(trace.string()),
            trace.string() + ": not a trace of `stairlab run --trace` (its header lacks 1 of the trace columns: zmp_qp_x_m)");
  const fs::path old = writeTrace(dir / "old.csv", "zmp_qp_x_m", 1);
  EXPECT_EQ(traceHeaderProblem(old.string()),
            old.string() + ": not a trace of `stairlab run --trace` (its header lacks 1 of the trace columns: zmp_qp_x_m)");
  EXPECT_EQ(runPlotCommand({trace.string()}, (dir / "out").string(), ""), 2);
  EXPECT_FALSE(fs::exists(dir / "out" / "walk-dcm.png")) << "nothing is drawn from bad input";
}

// A file that is not a trace (here a JSON result and a binary) is one line naming it, exit 2.
TEST(PlotCommand, NonTraceFileIsOneLine) {
  const fs::path dir = scratchDir();
  const fs::path json = dir / "result.json";
  std::ofstream(json) << "{\n  \"status\": \"done\"\n}\n";
  EXPECT_EQ(traceHeaderProblem(json.string()),
            json.string() + ": not a trace of `stairlab run --trace` (its header lacks " +
                std::to_string(scalarTraceColumns().size()) + " of the trace columns: "
                            "time_s, phase, step, dcm_ref_x_m, ...)");
  const fs::path binary = dir / "blob.bin";
  {
    std::ofstream out(binary, std::ios::binary);
    std::mt19937 rng(7);
    for (int i = 0; i < 4096; ++i) out.put(static_cast<char>(rng() & 0xff));
  }
  const std::string problem = traceHeaderProblem(binary.string());
  EXPECT_EQ(problem.rfind(binary.string() + ": not a trace of `stairlab run --trace`", 0), 0u) << problem;
  EXPECT_EQ(runPlotCommand({binary.string()}, (dir / "out").string(), ""), 2);
  const fs::path empty = dir / "empty.csv";
  std::ofstream{empty};
  EXPECT_EQ(traceHeaderProblem(empty.string()), empty.string() + ": empty file, expected a trace CSV of `stairlab run --trace`");
}

// The script run directly on a binary file: one line on stderr and exit status 2, no traceback.
TEST(PlotCommand, ScriptOnBinaryFileIsOneLine) {
  const fs::path dir = scratchDir();
  const fs::path binary = dir / "blob.bin";
  {
    std::ofstream out(binary, std::ios::binary);
    for (int i = 0; i < 256; ++i) out.put(static_cast<char>(0x80 + (i % 64)));
  }
  const std::string command = "/usr/bin/python3 " + std::string(STAIRLAB_SOURCE_DIR) + "/runner/plot/plot_traces.py --out " +
                              (dir / "out").string() + " -- " + binary.string() + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  for (int c; (c = std::fgetc(pipe)) != EOF;) output += static_cast<char>(c);
  const int status = pclose(pipe);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_EQ(output, "plot_traces.py: error: " + binary.string() + ": not a trace CSV (UnicodeDecodeError)\n");
}

TEST(PlotCommand, MissingFileFails) {
  const fs::path dir = scratchDir();
  EXPECT_NE(runPlotCommand({(dir / "absent.csv").string()}, (dir / "out").string(), ""), 0);
}

TEST(PlotCommand, NoTraceFails) {
  const fs::path dir = scratchDir();
  EXPECT_NE(runPlotCommand({}, (dir / "out").string(), ""), 0);
}

}  // namespace
}  // namespace stairlab
