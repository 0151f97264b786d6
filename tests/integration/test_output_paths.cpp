// Outputs never destroy what is at their path (runner/common/OutputFile.h): devices and FIFOs are
// written through, a symbolic link keeps pointing where it did while its target is replaced
// atomically, "-" is stdout; and no lost write, to a file, a device or stdout, exits 0. Numeric
// options that are no finite, positive number of seconds are refused (exit 2, one line).
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "runner/common/ExitCode.h"
#include "runner/common/OutputFile.h"
#include "runner/common/StorageError.h"
#include "runner/common/TraceFormat.h"
#include "runner/sim/TraceRow.h"
#include "runner/sim/TraceWriter.h"
#include "tests/StairlabCli.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

const std::string kFlat = "experiments/flat-walk.yaml";
const std::string kShort = "simulation.duration_s=0.05";  // 10 control cycles

fs::path scratchDir() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(testing::TempDir()) / ("stairlab_outputs_" + std::to_string(::getpid())) / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

using namespace test_support;  // stairlabBinary, runStairlab, expectBadInput, ... (tests/StairlabCli.h)

// What a descriptor still reads from its start: the content of the file it opened, even after
// that file was renamed over.
std::string readDescriptor(int fd) {
  std::string text;
  char buffer[4096];
  for (off_t at = 0;;) {
    const ssize_t n = ::pread(fd, buffer, sizeof buffer, at);
    if (n <= 0) return text;
    text.append(buffer, static_cast<size_t>(n));
    at += n;
  }
}

// Names in `dir` that look like a temporary file ("<target>.tmp.<pid>.<n>").
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(entry.path().string());
  return found;
}

// Reads a FIFO to its end in a thread; finish() releases a reader still waiting for a writer
// (the output went somewhere else) and returns what it read.
class FifoReader {
 public:
  explicit FifoReader(const fs::path& fifo) : fifo_(fifo), thread_([this] {
    const int fd = ::open(fifo_.c_str(), O_RDONLY);
    if (fd < 0) return;
    char buffer[4096];
    for (ssize_t n; (n = ::read(fd, buffer, sizeof buffer)) > 0;) text_.append(buffer, static_cast<size_t>(n));
    ::close(fd);
  }) {}
  ~FifoReader() {
    if (thread_.joinable()) finish();
  }
  std::string finish() {
    const int release = ::open(fifo_.c_str(), O_WRONLY | O_NONBLOCK);
    if (release >= 0) ::close(release);
    thread_.join();
    return text_;
  }

 private:
  fs::path fifo_;
  std::string text_;
  std::thread thread_;
};

void requireBinary() { ASSERT_EQ(::access(stairlabBinary().c_str(), X_OK), 0) << stairlabBinary() << ": build the stairlab target first"; }

// A results database with one done run, made by `stairlab sweep`.
std::string oneRunDatabase(const fs::path& dir) {
  const std::string db = (dir / "one.db").string();
  const CliResult r = runStairlab({"sweep", kFlat, kShort, "--db", db, "--jobs", "1"}, dir);
  EXPECT_EQ(r.status, kExitDone) << r.err;
  return db;
}

TEST(OutputFile, FifoIsWrittenThroughNotReplaced) {
  const fs::path dir = scratchDir();
  const fs::path fifo = dir / "results.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  FifoReader reader(fifo);
  writeOutputFile(fifo.string(), "{\"a\": 1}\n");
  EXPECT_EQ(reader.finish(), "{\"a\": 1}\n");
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
}

// The link stays a link to the same name; its target's old inode keeps the old text (replaced by
// a rename, never truncated in place) and the name reads the new text.
TEST(OutputFile, SymlinkIsKeptAndItsTargetReplacedAtomically) {
  const fs::path dir = scratchDir();
  fs::create_directories(dir / "store");
  std::ofstream(dir / "store" / "result.json") << "old\n";
  fs::permissions(dir / "store" / "result.json", fs::perms::owner_read | fs::perms::owner_write);
  fs::create_symlink("store/result.json", dir / "latest.json");
  const int old_target = ::open((dir / "store" / "result.json").c_str(), O_RDONLY);
  ASSERT_GE(old_target, 0);
  writeOutputFile((dir / "latest.json").string(), "new\n");
  EXPECT_TRUE(fs::is_symlink(dir / "latest.json"));
  EXPECT_EQ(fs::read_symlink(dir / "latest.json"), fs::path("store/result.json"));
  EXPECT_EQ(readText(dir / "store" / "result.json"), "new\n");
  EXPECT_EQ(readDescriptor(old_target), "old\n") << "the target was rewritten in place, not replaced";
  ::close(old_target);
  EXPECT_EQ(fs::status(dir / "store" / "result.json").permissions(), fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
  EXPECT_EQ(temporaries(dir / "store"), std::vector<std::string>{});
}

// A link to a missing file creates that file, beside which the temporary was made.
TEST(OutputFile, DanglingSymlinkCreatesItsTarget) {
  const fs::path dir = scratchDir();
  fs::create_symlink("runs/seed-1.json", dir / "latest.json");
  writeOutputFile((dir / "latest.json").string(), "{}\n");
  EXPECT_TRUE(fs::is_symlink(dir / "latest.json"));
  EXPECT_EQ(readText(dir / "runs" / "seed-1.json"), "{}\n");
}

TEST(OutputFile, RegularFileIsReplacedAtomically) {
  const fs::path dir = scratchDir();
  std::ofstream(dir / "trace.csv") << "old\n";
  const int old_file = ::open((dir / "trace.csv").c_str(), O_RDONLY);
  ASSERT_GE(old_file, 0);
  TraceRow row;
  row.tau_nm.setZero(1);
  row.q_rad.setZero(1);
  {
    TraceWriter trace((dir / "trace.csv").string(), {"J"});
    trace.write(row);
    EXPECT_EQ(readText(dir / "trace.csv"), "old\n") << "visible before commit()";
    trace.commit();
  }
  EXPECT_EQ(readText(dir / "trace.csv").rfind(std::string(kTraceFormatLine) + "\n" + TraceWriter::header({"J"}) + "\n", 0), 0u);
  EXPECT_EQ(readDescriptor(old_file), "old\n");
  ::close(old_file);
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
}

TEST(OutputFile, DevNullTakesEveryOutput) {
  writeOutputFile("/dev/null", "{}\n");
  TraceRow row;
  row.tau_nm.setZero(1);
  row.q_rad.setZero(1);
  TraceWriter trace("/dev/null", {"J"});
  trace.write(row);
  trace.commit();
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST(OutputFile, FullDeviceIsAStorageError) {
  try {
    writeOutputFile("/dev/full", "{}\n");
    ADD_FAILURE() << "a write to /dev/full succeeded";
  } catch (const StorageError& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/full: cannot write file: No space left on device");
  }
  TraceRow row;
  row.tau_nm.setZero(1);
  row.q_rad.setZero(1);
  TraceWriter trace("/dev/full", {"J"});
  trace.write(row);
  try {
    trace.commit();
    ADD_FAILURE() << "a trace on /dev/full was committed";
  } catch (const StorageError& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/full: cannot write trace: No space left on device");
  }
}

// A full device of our own (mknod c 1 7, as /dev/full): the write fails with exit 3 and the node
// is still the device afterwards, not a regular file renamed over it.
TEST(OutputFile, PrivateFullDeviceIsWrittenThroughAndKept) {
  requireBinary();
  if (::geteuid() != 0) GTEST_SKIP() << "mknod needs root";
  const fs::path dir = scratchDir();
  const fs::path device = dir / "full";
  if (::mknod(device.c_str(), S_IFCHR | 0600, ::makedev(1, 7)) != 0) GTEST_SKIP() << "mknod: " << std::strerror(errno);
  const int probe = ::open(device.c_str(), O_WRONLY);
  if (probe < 0) GTEST_SKIP() << device << ": " << std::strerror(errno) << " (a nodev mount?)";
  ::close(probe);
  const CliResult r = runStairlab({"run", kFlat, kShort, "--out", device.string()}, dir);
  EXPECT_EQ(r.status, kExitStorageFailed);
  EXPECT_EQ(r.err, "stairlab: " + device.string() + ": cannot write file: No space left on device\n");
  struct stat st {};
  ASSERT_EQ(::stat(device.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_EQ(st.st_rdev, ::makedev(1, 7));
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
}

TEST(OutputCli, DevNullAndAFifoTakeRunOutputs) {
  requireBinary();
  const fs::path dir = scratchDir();
  const CliResult null = runStairlab({"run", kFlat, kShort, "--out", "/dev/null", "--trace", "/dev/null"}, dir);
  EXPECT_EQ(null.status, kExitDone) << null.err;
  EXPECT_EQ(null.err, "");
  const fs::path fifo = dir / "trace.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  FifoReader reader(fifo);
  const CliResult traced = runStairlab({"run", kFlat, kShort, "--trace", fifo.string()}, dir);
  const std::string trace = reader.finish();
  EXPECT_EQ(traced.status, kExitDone) << traced.err;
  EXPECT_EQ(trace.rfind(std::string(kTraceFormatLine) + "\ntime_s,phase,step,", 0), 0u) << trace.substr(0, 80);
  EXPECT_EQ(std::count(trace.begin(), trace.end(), '\n'), 12) << "format line, header and 10 cycles";
  EXPECT_TRUE(fs::is_fifo(fifo));
}

// "-" is stdout; the report that would go there moves to stderr.
TEST(OutputCli, DashIsStdout) {
  requireBinary();
  const fs::path dir = scratchDir();
  const CliResult out = runStairlab({"run", kFlat, kShort, "--out", "-"}, dir);
  EXPECT_EQ(out.status, kExitDone) << out.err;
  EXPECT_EQ(out.out.rfind("{\n  \"status\": \"done\",\n  \"experiment\": \"flat-walk\",", 0), 0u) << out.out.substr(0, 80);
  EXPECT_EQ(out.err.rfind("loaded " + kFlat + " (robot ", 0), 0u) << out.err;  // which files ran, then the report
  EXPECT_NE(out.err.find("\nflat-walk: completed\n"), std::string::npos) << out.err;
  const CliResult trace = runStairlab({"run", kFlat, kShort, "--trace", "-", "--json"}, dir);
  EXPECT_EQ(trace.status, kExitDone) << trace.err;
  EXPECT_EQ(trace.out.rfind(std::string(kTraceFormatLine) + "\ntime_s,phase,step,", 0), 0u) << trace.out.substr(0, 80);
  EXPECT_EQ(std::count(trace.out.begin(), trace.out.end(), '\n'), 12) << "only the trace on stdout";
  EXPECT_EQ(trace.err.rfind("{\n  \"status\": \"done\"", 0), 0u) << trace.err.substr(0, 80);
  const CliResult both = runStairlab({"run", kFlat, kShort, "--trace", "-", "--out", "-"}, dir);
  EXPECT_EQ(both.status, kExitBadInput);
  EXPECT_EQ(both.err, "stairlab: command line: options '--out' and '--trace' are both - (stdout): give one of them a file\n");

  const std::string db = oneRunDatabase(dir);
  const CliResult csv = runStairlab({"export", db, "--csv", "-"}, dir);
  EXPECT_EQ(csv.status, kExitDone) << csv.err;
  EXPECT_EQ(csv.out.rfind("run_id,experiment,status,", 0), 0u) << csv.out.substr(0, 80);
  EXPECT_EQ(std::count(csv.out.begin(), csv.out.end(), '\n'), 2) << "header and the one run";
  EXPECT_EQ(csv.err.rfind("stdout: 1 runs, ", 0), 0u) << csv.err;
}

// /dev/stdout is this process's descriptor 1: with stdout a file, the printout and the --out copy
// both land in it, one after the other (not the file replaced, nor rewritten from its start).
TEST(OutputCli, DevStdoutIsWrittenThroughTheDescriptor) {
  requireBinary();
  const fs::path dir = scratchDir();
  const CliResult r = runStairlab({"run", kFlat, kShort, "--json", "--out", "/dev/stdout"}, dir);
  EXPECT_EQ(r.status, kExitDone) << r.err;
  ASSERT_EQ(r.out.size() % 2, 0u) << r.out;
  EXPECT_EQ(r.out.substr(0, r.out.size() / 2), r.out.substr(r.out.size() / 2));
  EXPECT_EQ(r.out.rfind("{\n  \"status\": \"done\"", 0), 0u);
}

// Memory running out is the machine's limit (exit 3, one line), not bad input: an aligned table of
// 100 MB (under its 128 MiB cap) with the address space limited to 60 MB.
TEST(OutputCli, OutOfMemoryIsExitThreeNotBadInput) {
  requireBinary();
  const fs::path dir = scratchDir();
  const std::string db = oneRunDatabase(dir);
  const std::string sql =
      "WITH RECURSIVE c(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM c LIMIT 100) SELECT printf('%.*c', 1000000, 'x') AS t FROM c";
  const fs::path err = dir / "oom-stderr";
  const std::string command = "ulimit -v 60000 && '" + stairlabBinary() + "' query '" + db + "' \"" + sql + "\" >/dev/null 2>'" +
                              err.string() + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), kExitStorageFailed);
  const std::string text = readText(err);
  EXPECT_NE(text.find("out of memory"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
}

// A printout that cannot be written is a storage failure, never exit 0.
TEST(OutputCli, LostStdoutIsAStorageFailure) {
  requireBinary();
  const fs::path dir = scratchDir();
  const std::string db = oneRunDatabase(dir);
  struct Case {
    std::vector<std::string> args;
    std::string redirect, message;
  };
  const std::string full = "stairlab: stdout: cannot write: No space left on device\n";
  const std::string closed = "stairlab: stdout: cannot write: Bad file descriptor\n";
  const std::vector<Case> cases = {
      {{"run", kFlat, kShort, "--json"}, ">/dev/full", full},
      {{"run", kFlat, kShort}, ">/dev/full", full},
      {{"run", kFlat, kShort, "--json"}, ">&-", closed},
      {{"run", kFlat, kShort, "--out", "-"}, ">/dev/full", full},
      {{"run", kFlat, kShort, "--trace", "-"}, ">&-", closed},
      {{"query", db, "SELECT run_id, status FROM results", "--csv"}, ">/dev/full", full},
      {{"query", db, "SELECT run_id, status FROM results", "--json"}, ">&-", closed},
      {{"export", db, "--csv", "-"}, ">/dev/full", full},
      {{"export", db, "--csv", "/dev/full"}, "", "stairlab: /dev/full: cannot write file: No space left on device\n"},
      {{"runs", db}, ">/dev/full", full},
      {{"keys"}, ">/dev/full", full},
      {{"--help"}, ">/dev/full", full},
  };
  for (const Case& c : cases) {
    std::string words;
    for (const auto& a : c.args) words += " " + a;
    const CliResult r = runStairlab(c.args, dir, c.redirect);
    EXPECT_EQ(r.status, kExitStorageFailed) << "stairlab" << words << " " << c.redirect;
    // One line of stairlab's, the last; before it only the report that "-" moved to stderr.
    EXPECT_TRUE(r.err.ends_with(c.message)) << "stairlab" << words << " " << c.redirect << ": " << r.err;
    EXPECT_EQ(r.err.find("stairlab: "), r.err.size() - c.message.size()) << "stairlab" << words << ": " << r.err;
  }
}

TEST(OutputCli, WallClockOptionsMustBePositiveFiniteSeconds) {
  requireBinary();
  const fs::path dir = scratchDir();
  const std::string db = oneRunDatabase(dir);
  const std::string run_timeout =
      "stairlab: command line: option '--run-timeout': expected a positive finite number of seconds, at most 604800 (a "
      "week), or 0 for 20 x the simulated time + 60 s, got ";
  const std::string timeout =
      "stairlab: command line: option '--timeout': expected a positive finite number of seconds, at most 604800 (a week), got ";
  const std::string poll =
      "stairlab: command line: option '--poll': expected a positive finite number of seconds, at most 604800 (a week), got ";
  std::vector<BadInputCase> cases;
  for (const auto& [value, printed] : std::vector<std::pair<std::string, std::string>>{
           {"inf", "inf"}, {"1e400", "inf"}, {"nan", "nan"}, {"-1", "-1"}, {"1e300", "1e+300"}}) {
    cases.push_back({{"sweep", kFlat, "--dry-run", "--run-timeout", value}, run_timeout + printed});
    cases.push_back({{"tune", kFlat, "--db", (dir / "tune.db").string(), "--run-timeout", value}, run_timeout + printed});
    cases.push_back({{"query", db, "SELECT 1", "--timeout", value}, timeout + printed});
    cases.push_back({{"export", db, "--csv", (dir / "out.csv").string(), "--timeout", value}, timeout + printed});
    cases.push_back({{"slurm", kFlat, "--db", (dir / "slurm.db").string(), "--tasks", "1", "--poll", value}, poll + printed});
  }
  cases.push_back({{"query", db, "SELECT 1", "--timeout", "0"}, timeout + "0"});
  cases.push_back({{"export", db, "--csv", (dir / "out.csv").string(), "--timeout=-0.5"}, timeout + "-0.5"});
  expectBadInput(cases, dir);
  EXPECT_FALSE(fs::exists(dir / "tune.db"));
  EXPECT_FALSE(fs::exists(dir / "out.csv"));
  EXPECT_FALSE(fs::exists(dir / "slurm.slurm"));
  const CliResult zero = runStairlab({"sweep", kFlat, "--dry-run", "--run-timeout", "0"}, dir);
  EXPECT_EQ(zero.status, kExitDone) << "0: the default limit\n" << zero.err;
}

}  // namespace
}  // namespace stairlab
