// `stairlab rerun` and `stairlab compare` on real databases: a run of the one-step Fig. 4
// experiment (0.5 s of simulation) is reproduced bit for bit from the database alone, even after
// its experiment file is gone; a changed URDF is reported as a provenance change with the metrics
// it moved; compare lines up the common configs of two databases made through ResultsDatabase.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "runner/store/ResultsDatabase.h"
#include "runner/sweep/SweepCommand.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

std::string stairlabBinary() {
  if (const char* env = std::getenv("STAIRLAB_BINARY"); env && *env) return env;
  return (fs::read_symlink("/proc/self/exe").parent_path() / "stairlab").string();
}

// Runs `stairlab ARGS` and returns its exit code with stdout and stderr in `out`.
int stairlab(const std::string& args, std::string& out) {
  FILE* pipe = popen((stairlabBinary() + " " + args + " 2>&1").c_str(), "r");
  out.clear();
  char buffer[4096];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class RerunCompareTest : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(access(stairlabBinary().c_str(), X_OK), 0) << stairlabBinary() << " missing: build the stairlab target first";
    char pattern[] = "/tmp/stairlab-rerun-test-XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  // One short run of an experiment whose URDF is a copy in the test directory.
  std::string sweepOneRun(const std::string& db) {
    fs::copy_file(std::string(STAIRLAB_SOURCE_DIR) + "/assets/hrp4/hrp4.urdf", path("hrp4.urdf"), fs::copy_options::overwrite_existing);
    const std::string file = path("one.yaml");
    std::ofstream(file) << "name: one\nrobot: {urdf: " << path("hrp4.urdf")
                        << "}\nscene: {file: " << STAIRLAB_SOURCE_DIR
                        << "/assets/scenes/airbus-staircase.yaml, num_steps: 1}\nsimulation: {duration_s: 0.5}\n";
    SweepOptions o;
    o.experiment_path = file;
    o.db_path = path(db);
    o.jobs = 1;
    o.executable = stairlabBinary();
    EXPECT_EQ(runSweepCommand(o), 0);
    return file;
  }
  std::string dir_;
};

TEST_F(RerunCompareTest, RerunReproducesAStoredRunBitForBitFromTheDatabaseAlone) {
  const std::string file = sweepOneRun("a.db");
  fs::remove(file);  // the database alone
  std::string out;
  ASSERT_EQ(stairlab("rerun " + path("a.db") + " 1 --trace " + path("t.csv"), out), 0) << out;
  EXPECT_NE(out.find("metrics: all "), std::string::npos) << out;
  EXPECT_NE(out.find(" bit-identical to the stored ones"), std::string::npos) << out;
  EXPECT_NE(out.find("provenance: unchanged"), std::string::npos) << out;
  EXPECT_NE(readText(path("t.csv")).find('\n'), std::string::npos) << "the trace is written";

  EXPECT_EQ(stairlab("rerun " + path("a.db") + " 99", out), 2);
  EXPECT_NE(out.find("run 99: no such run"), std::string::npos) << out;
}

// A database written by an older stairlab lacks the metrics added since: rerun names them, does not
// count them as differences, and still says the stored ones are reproduced (exit 0).
TEST_F(RerunCompareTest, MetricsAddedSinceTheRunAreNamedNotCountedAsDifferences) {
  sweepOneRun("a.db");
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path("a.db").c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "DELETE FROM metrics WHERE name IN ('peak_mech_power_w', 'push_impulse_applied_ns')", nullptr,
                         nullptr, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_changes(raw), 2) << "both metrics were stored";
  sqlite3_close(raw);
  std::string out;
  ASSERT_EQ(stairlab("rerun " + path("a.db") + " 1", out), 0) << out;
  EXPECT_NE(out.find(" bit-identical to the stored ones"), std::string::npos) << out;
  EXPECT_NE(out.find("metrics added since the run (not stored, not compared): "), std::string::npos) << out;
  EXPECT_NE(out.find("push_impulse_applied_ns"), std::string::npos) << out;
  EXPECT_NE(out.find("peak_mech_power_w"), std::string::npos) << out;
}

// Issue 11: one command from a stored row to its 3-D replay page (trace and run JSON beside it).
TEST_F(RerunCompareTest, RerunWritesTheReplayPageOfTheStoredRun) {
  sweepOneRun("a.db");
  std::string out;
  ASSERT_EQ(stairlab("rerun " + path("a.db") + " 1 --replay " + path("r.html"), out), 0) << out;
  const std::string page = readText(path("r.html"));
  EXPECT_NE(page.find("<html"), std::string::npos) << "an HTML page is written";
  EXPECT_EQ(page.find("<script src"), std::string::npos) << "self-contained: no external script";
  EXPECT_NE(readText(path("r-trace.csv")).find("root_x_m"), std::string::npos) << "the trace beside the page has the root pose";
  EXPECT_NE(readText(path("r.json")).find("\"params\""), std::string::npos) << "the run JSON beside the page";
}

TEST_F(RerunCompareTest, ChangedUrdfIsReportedAsAProvenanceChange) {
  sweepOneRun("a.db");
  // 10 % more mass on the root link: the same config, another model.
  std::string urdf = readText(path("hrp4.urdf"));
  const size_t at = urdf.find("<mass value=\"");
  ASSERT_NE(at, std::string::npos);
  const size_t begin = at + 13, end = urdf.find('"', begin);
  urdf.replace(begin, end - begin, std::to_string(1.1 * std::stod(urdf.substr(begin, end - begin))));
  std::ofstream(path("hrp4.urdf")) << urdf;
  std::string out;
  EXPECT_EQ(stairlab("rerun " + path("a.db") + " 1", out), 1) << out;
  EXPECT_NE(out.find("provenance changed since the run:"), std::string::npos) << out;
  EXPECT_NE(out.find("robot.urdf (" + path("hrp4.urdf") + ") sha256: "), std::string::npos) << out;
  EXPECT_NE(out.find("dcm_error_rms_m: stored "), std::string::npos) << out;
}

// A done run of config `hash` with `dcm` as its DCM error.
void addRun(ResultsDatabase& db, int64_t experiment, const std::string& hash, double kp, double dcm) {
  const RunClaim claim = db.claimRun(experiment, hash, "{\"stabilizer.dcm.kp\": " + std::to_string(kp) + "}", 0, false);
  db.finishRun(claim.run_id, "{\"status\": \"done\", \"params\": {\"stabilizer.dcm.kp\": \"" + std::to_string(kp) +
                                 "\"}, \"metrics\": {\"fell\": 0, \"dcm_error_rms_m\": " + std::to_string(dcm) +
                                 ", \"wall_time_s\": " + std::to_string(dcm * 1000) + "}}");
}

TEST_F(RerunCompareTest, CompareLinesUpCommonConfigsAndPrintsTheirDifferences) {
  {
    ResultsDatabase a = ResultsDatabase::open(path("a.db"));
    const int64_t ea = a.ensureExperiment({"x", "x.yaml", "name: x\n", ""});
    addRun(a, ea, "h1", 1, 0.010);
    addRun(a, ea, "h2", 2, 0.020);
    addRun(a, ea, "h3", 3, 0.030);
    const int64_t ey = a.ensureExperiment({"y", "y.yaml", "name: y\n", ""});
    addRun(a, ey, "h2", 2, 0.025);
    ResultsDatabase b = ResultsDatabase::open(path("b.db"));
    const int64_t eb = b.ensureExperiment({"x", "x.yaml", "name: x\n", ""});
    addRun(b, eb, "h2", 2, 0.020);
    addRun(b, eb, "h3", 3, 0.035);
    addRun(b, eb, "h4", 4, 0.040);
  }
  std::string out;
  ASSERT_EQ(stairlab("compare " + path("a.db") + " " + path("b.db"), out), 0) << out;
  EXPECT_NE(out.find("2 common configs, 1 only in A, 1 only in B"), std::string::npos) << out;
  EXPECT_NE(out.find("1 of 2 common configs have identical metrics"), std::string::npos) << out;
  EXPECT_NE(out.find("(kp=3.000000): dcm_error_rms_m 0.03 -> 0.035 (0.005"), std::string::npos) << out;
  EXPECT_EQ(out.find("wall_time_s"), std::string::npos) << "timings are not compared:\n" << out;

  ASSERT_EQ(stairlab("compare " + path("a.db") + " --experiments x y", out), 0) << out;
  EXPECT_NE(out.find("1 common configs, 2 only in A, 0 only in B"), std::string::npos) << out;
  EXPECT_NE(out.find("dcm_error_rms_m 0.02 -> 0.025"), std::string::npos) << out;
  EXPECT_EQ(stairlab("compare " + path("a.db") + " --experiments x z", out), 2);
  EXPECT_NE(out.find("experiment 'z': no such experiment"), std::string::npos) << out;
  EXPECT_EQ(stairlab("compare " + path("a.db"), out), 2) << out;
}

}  // namespace
}  // namespace stairlab
