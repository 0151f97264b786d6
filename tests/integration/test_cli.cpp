// The `stairlab` binary's failure modes: every bad input is one line on stderr naming what is
// wrong, with the exit status of runner/common/ExitCode.h; the printout and the JSON of `run` name
// exactly the metrics' field list.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "runner/common/ExitCode.h"
#include "runner/cli/OutputsCommand.h"
#include "runner/config/ClosedLoopMetrics.h"
#include "runner/sim/TraceRow.h"
#include "tests/StairlabCli.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

fs::path scratchDir() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(testing::TempDir()) / ("stairlab_cli_" + std::to_string(::getpid())) / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

using namespace test_support;  // stairlabBinary, runStairlab, expectBadInput, ... (tests/StairlabCli.h)

const std::string kFlat = "experiments/flat-walk.yaml";

TEST(Cli, BadInputIsOneLineAndExitTwo) {
  const fs::path dir = scratchDir();
  fs::create_directories(dir / "folder");
  std::ofstream(dir / "result.json") << "{\n  \"status\": \"done\"\n}\n";
  const std::string folder = (dir / "folder").string(), json = (dir / "result.json").string();
  const std::vector<BadInputCase> cases = {
      {{"frobnicate"}, "stairlab: unknown subcommand 'frobnicate' (see stairlab --help)"},
      {{"frobnicate", "--json"}, "stairlab: unknown subcommand 'frobnicate' (see stairlab --help)"},
      {{}, "stairlab: a subcommand is required (see stairlab --help)"},
      {{"--frob"}, "stairlab: unknown option '--frob' (see stairlab --help)"},
      {{"run", kFlat, "--frob"}, "stairlab: run: unknown option '--frob' (see stairlab run --help)"},
      {{"bench", "--seconds=-1"}, "stairlab: command line: option '--seconds': expected a number in [0, 600] s (0: the whole climb), got -1"},
      {{"bench", "--seconds", "-1"}, "stairlab: command line: option '--seconds': expected a number in [0, 600] s (0: the whole climb), got -1"},
      {{"stand", "--duration", "0"}, "stairlab: command line: option '--duration': expected a number in (0, 3600] s, got 0"},
      {{"stand", "--duration", "1e9"}, "stairlab: command line: option '--duration': expected a number in (0, 3600] s, got 1e+09"},
      {{"run", kFlat, "--out", folder}, "stairlab: command line: option '--out': '" + folder + "' is a directory, expected a file path"},
      {{"run", kFlat, "--trace", folder}, "stairlab: command line: option '--trace': '" + folder + "' is a directory, expected a file path"},
      {{"plot", json, "--out", folder},
       "stairlab plot: " + json + ": not a trace of `stairlab run --trace` (its header lacks " +
           std::to_string(scalarTraceColumns().size()) + " of the trace columns: "
                                  "time_s, phase, step, dcm_ref_x_m, ...)"},
  };
  expectBadInput(cases, dir);
  EXPECT_TRUE(fs::is_empty(dir / "folder")) << "nothing written";
}

TEST(Cli, HelpExitsZero) {
  const fs::path dir = scratchDir();
  const CliResult r = runStairlab({"--help"}, dir);
  EXPECT_EQ(r.status, kExitDone);
  EXPECT_NE(r.out.find("outputs"), std::string::npos);
}

// --version names the project version and the checkout's commit (12 hex digits, or "unknown").
TEST(Cli, VersionNamesTheCommit) {
  const fs::path dir = scratchDir();
  const CliResult r = runStairlab({"--version"}, dir);
  EXPECT_EQ(r.status, kExitDone);
  EXPECT_EQ(r.out.rfind("stairlab " STAIRLAB_VERSION " (commit ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find(")"), std::string::npos);
}

// `keys PATTERN` keeps the keys containing the text, or matching a glob; no match is bad input.
TEST(Cli, KeysFilterByPattern) {
  const fs::path dir = scratchDir();
  CliResult r = runStairlab({"keys", "admittance.cop_"}, dir);
  EXPECT_EQ(r.status, kExitDone);
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << r.out;  // cop_x, cop_y
  r = runStairlab({"keys", "gait.*_s"}, dir);
  EXPECT_EQ(r.status, kExitDone);
  std::istringstream lines(r.out);
  int n = 0;
  for (std::string line; std::getline(lines, line); ++n) {
    const std::string key = line.substr(0, line.find(' '));
    EXPECT_EQ(key.rfind("gait.", 0), 0u) << key;
    EXPECT_EQ(key.substr(key.size() - 2), "_s") << key;
  }
  EXPECT_GE(n, 5);
  r = runStairlab({"keys", "no_such_key"}, dir);
  EXPECT_EQ(r.status, kExitBadInput);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// A result that cannot be written after the run is a storage failure (3), not bad input, and
// leaves no temporary file.
TEST(Cli, UnwritableResultIsStorageFailure) {
  const fs::path dir = scratchDir();
  const std::string out = "/proc/stairlab-no-such-dir/result.json";
  const CliResult r = runStairlab({"run", kFlat, "simulation.duration_s=0.05", "--out", out}, dir);
  EXPECT_EQ(r.status, kExitStorageFailed) << r.err;
  EXPECT_EQ(r.err.rfind("stairlab: " + out + ": cannot write file: ", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
}

// Hostile experiment files are bad input, refused before anything runs or is written, by every
// command that reads one: an alias bomb (9^9 nodes; before, minutes at 100 % CPU), a second document.
TEST(Cli, HostileYamlIsRefusedBeforeAnythingRuns) {
  const fs::path dir = scratchDir();
  std::string bomb = "name: bomb\nx0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (int i = 1; i <= 9; ++i) {
    bomb += "x" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) bomb += (k ? ", *a" : "*a") + std::to_string(i - 1);
    bomb += "]\n";
  }
  const std::string bomb_path = (dir / "bomb.yaml").string(), two_path = (dir / "two.yaml").string();
  std::ofstream(bomb_path) << bomb;
  std::ofstream(two_path) << "name: one\n---\nname: two\n";
  const std::string db = (dir / "out.db").string();
  const std::string nodes = "stairlab: " + bomb_path + ": more than 200000 YAML nodes, aliases expanded (expected at most 200000) at line 7";
  const std::string second = "stairlab: " + two_path + ": a second YAML document (expected one document; '---' starts another) at line 2";
  const std::vector<BadInputCase> cases = {
      {{"run", bomb_path}, nodes},
      {{"sweep", bomb_path, "--db", db}, nodes},
      {{"sweep", bomb_path, "--dry-run"}, nodes},
      {{"tune", bomb_path, "--db", db}, nodes},
      {{"slurm", bomb_path, "--db", db, "--tasks", "2"}, nodes},
      {{"stand", "--scene", bomb_path}, nodes},
      {{"run", two_path}, second},
      {{"sweep", two_path, "--dry-run"}, second},
  };
  expectBadInput(cases, dir);
  EXPECT_FALSE(fs::exists(db)) << "nothing written";
}

// Memory that runs out is a resource failure (3) in one line, never bad input (2): a 150 000-value
// list (within the YAML bounds; yaml-cpp needs ~150 MB for it) under a 100 MB address-space limit.
TEST(Cli, OutOfMemoryIsExitThree) {
  const fs::path dir = scratchDir();
  std::string list = "1";
  for (int i = 1; i < 150000; ++i) list += ", 1";
  const std::string wide = (dir / "wide.yaml").string();
  std::ofstream(wide) << "name: wide\nsweep:\n  parameters:\n    stabilizer.dcm.kp: [" << list << "]\n";
  const auto limited = [&](const std::vector<std::string>& args) {
    std::string command = "ulimit -v 100000 && cd '" + std::string(STAIRLAB_SOURCE_DIR) + "' && '" + stairlabBinary() + "'";
    for (const auto& a : args) command += " '" + a + "'";
    command += " >'" + (dir / "stdout").string() + "' 2>'" + (dir / "stderr").string() + "'";
    const int status = std::system(command.c_str());
    return CliResult{WIFEXITED(status) ? WEXITSTATUS(status) : -1, readText(dir / "stdout"), readText(dir / "stderr")};
  };
  const CliResult small = limited({"keys", "gait.com"});
  if (small.status != kExitDone) GTEST_SKIP() << "stairlab does not start under ulimit -v 100000 here: " << small.err;
  const CliResult r = limited({"sweep", wide, "--dry-run"});
  EXPECT_EQ(r.status, kExitStorageFailed) << r.err;
  EXPECT_EQ(r.err, "stairlab: out of memory (std::bad_alloc)\n");
  const CliResult unlimited = runStairlab({"sweep", wide, "--dry-run"}, dir);
  EXPECT_EQ(unlimited.status, kExitBadInput) << "without the limit, the list's length is the error";
  EXPECT_EQ(unlimited.err, "stairlab: " + wide + ": sweep parameter 'stabilizer.dcm.kp': expected at most 100000 values, got 150000\n");
}

// --jobs starts that many simulations at once: at most 4 per core, refused before anything runs.
TEST(Cli, JobsAreBoundedByTheCores) {
  const fs::path dir = scratchDir();
  const long cores = std::max(1L, sysconf(_SC_NPROCESSORS_ONLN));
  const std::string db = (dir / "out.db").string();
  for (const std::string& jobs : {std::string("-1"), std::to_string(4 * cores + 1), std::string("100000000")})
    for (const std::vector<std::string>& args : {std::vector<std::string>{"sweep", kFlat, "--db", db, "--jobs", jobs},
                                                 std::vector<std::string>{"tune", kFlat, "--db", db, "--jobs", jobs}}) {
      const CliResult r = runStairlab(args, dir);
      EXPECT_EQ(r.status, kExitBadInput) << args[0] << " --jobs " << jobs;
      EXPECT_EQ(r.err, "stairlab: command line: option '--jobs': expected a count in [0, " + std::to_string(4 * cores) +
                           "] (0: one per core; at most 4 per core, " + std::to_string(cores) + " cores here), got " + jobs + "\n");
    }
  EXPECT_FALSE(fs::exists(db));
}

std::vector<std::string> metricKeys() {
  std::vector<std::string> keys;
  ClosedLoopMetrics m;
  visitFields(m, [&](const char* key, const auto&, const FieldInfo&) { keys.emplace_back(key); });
  return keys;
}

// The text printout (after its first line), the JSON's "metrics" and the --out file name the
// field list's metrics, in order.
TEST(Cli, RunPrintoutAndJsonNameTheFieldList) {
  const fs::path dir = scratchDir();
  const CliResult text = runStairlab({"run", kFlat, "simulation.duration_s=0.1"}, dir);
  ASSERT_EQ(text.status, kExitDone) << text.err;
  std::istringstream lines(text.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("loaded " + kFlat + " (robot " + std::string(STAIRLAB_SOURCE_DIR) + "/assets/hrp4/hrp4.urdf, scene ", 0), 0u)
      << line;
  std::getline(lines, line);
  EXPECT_EQ(line, "flat-walk: completed");
  std::vector<std::string> printed;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string key;
    words >> key;
    printed.push_back(key);
  }
  EXPECT_EQ(printed, metricKeys());

  const fs::path out = dir / "result.json";
  const CliResult json = runStairlab({"run", kFlat, "simulation.duration_s=0.1", "--json", "--out", out.string()}, dir);
  ASSERT_EQ(json.status, kExitDone) << json.err;
  EXPECT_EQ(readText(out), json.out);
  const size_t metrics = json.out.find("\"metrics\": {");
  ASSERT_NE(metrics, std::string::npos);
  std::vector<std::string> keys;
  std::istringstream body(json.out.substr(metrics));
  std::getline(body, line);
  while (std::getline(body, line) && line.find('}') == std::string::npos)
    keys.push_back(line.substr(line.find('"') + 1, line.find("\": ") - line.find('"') - 1));
  EXPECT_EQ(keys, metricKeys());
}

TEST(Cli, OutputsMarkdownIsTheReadmeText) {
  const fs::path dir = scratchDir();
  const CliResult r = runStairlab({"outputs", "--markdown"}, dir);
  ASSERT_EQ(r.status, kExitDone) << r.err;
  EXPECT_EQ(r.out, outputsMarkdown());
  const CliResult plain = runStairlab({"outputs"}, dir);
  ASSERT_EQ(plain.status, kExitDone);
  EXPECT_NE(plain.out.find("  dcm_error_rms_m              m        RMS of ‖ξ_d − ξ_m‖"), std::string::npos) << plain.out;
}

}  // namespace
}  // namespace stairlab
