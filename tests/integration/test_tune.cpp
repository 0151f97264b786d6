// `stairlab tune`: the NLopt plumbing on a synthetic objective with a known minimum (no
// simulation), the `tune:` section's one-line errors, the command line's algorithm and budget
// being the ones checked, a database that is not an intact stairlab one left unwritten, and a real
// small tuning (the one-step Fig. 4 experiment cut to 0.5 s) killed with SIGKILL and started again:
// its finished evaluations are read back from the database, not run again, and the sequence
// equals an uninterrupted one's.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <gtest/gtest.h>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/tune/SceneObjective.h"
#include "runner/tune/TuneCommand.h"
#include "runner/tune/TuneDriver.h"
#include "runner/tune/TuneSpec.h"
#include "runner/store/TuningStore.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

const std::string kFig4 = std::string(STAIRLAB_SOURCE_DIR) + "/experiments/paper-fig4-com-admittance.yaml";

std::string stairlabBinary() {
  if (const char* env = std::getenv("STAIRLAB_BINARY"); env && *env) return env;
  return (fs::read_symlink("/proc/self/exe").parent_path() / "stairlab").string();
}

class TuneTest : public testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/stairlab-tune-test-XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  // An experiment tuning kp and kz over the rises `rises` (a YAML list), `budget` evaluations.
  std::string smallTune(const std::string& file_name, const std::string& name_and_scene, const std::string& duration_s,
                        const std::string& rises, int budget) const {
    return write(file_name, name_and_scene + "simulation: {duration_s: " + duration_s + "}\n"
                            "tune:\n  variables:\n    stabilizer.dcm.kp: {low: 1, high: 30, log: true}\n"
                            "    stabilizer.dcm.kz: {low: 0.1, high: 20, log: true}\n"
                            "  objective: {metric: dcm_error_rms_m, scenes: {scene.step_height_m: " + rises + "}}\n"
                            "  budget: " + std::to_string(budget) + "\n");
  }
  // `file` tuned into `db` by the stairlab binary's runs, one at a time.
  TuneOptions tuneOptions(const std::string& file, const std::string& db) const {
    TuneOptions o;
    o.experiment_path = file;
    o.db_path = path(db);
    o.executable = stairlabBinary();
    o.jobs = 1;
    return o;
  }
  std::string specError(const std::string& tune_section) const {
    const std::string file = write("e.yaml", "name: e\n" + tune_section);
    try {
      parseTuneSpec(loadExperiment(file), file);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  }
  std::string dir_;
};

// A bowl in log space with its minimum at kp 8, ki 12, kz 3 (inside the default bounds, away
// from the paper's start 5, 20, 2).
const std::vector<double> kMinimum = {8.0, 12.0, 3.0};
bool bowl(const std::vector<double>& x, TuneEvaluation& out) {
  double f = 0.0;
  for (size_t i = 0; i < x.size(); ++i) f += std::pow(std::log(x[i] / kMinimum[i]), 2);
  out.objective = f;
  out.runs = 1;
  return true;
}

// Relative distance tolerated from the minimum: BOBYQA converges to the 6-digit rounding; DIRECT
// subdivides boxes, so within its budget it gets within a few percent.
double relativeError(const TuneResult& r) {
  double worst = 0.0;
  const auto& best = r.evaluations.at(r.best).values;
  for (size_t i = 0; i < best.size(); ++i) worst = std::max(worst, std::fabs(best[i] / kMinimum[i] - 1.0));
  return worst;
}

TEST_F(TuneTest, LocalAndGlobalAlgorithmsFindTheSyntheticMinimumThroughNlopt) {
  TuneSpec spec;
  spec.variables = defaultTuneVariables();
  const std::vector<double> paper = {5.0, 20.0, 2.0};
  for (const char* algorithm : {"LN_BOBYQA", "LN_SBPLX", "LN_COBYLA"}) {
    spec.algorithm = algorithm;
    spec.budget = 300;
    const TuneResult r = runTuneDriver(spec, paper, bowl);
    ASSERT_GE(r.best, 0) << algorithm;
    EXPECT_LT(relativeError(r), 1e-3) << algorithm;
    EXPECT_LE(static_cast<int>(r.evaluations.size()), spec.budget) << algorithm;
    EXPECT_EQ(r.evaluations[0].values, paper) << algorithm << ": the first point is the file's";
  }
  spec.algorithm = "GN_DIRECT_L";
  spec.budget = 400;
  const TuneResult direct = runTuneDriver(spec, paper, bowl);
  EXPECT_LT(relativeError(direct), 0.05);
  EXPECT_EQ(static_cast<int>(direct.evaluations.size()), spec.budget);
}

TEST_F(TuneTest, SameSeedSameSequenceAndEvaluationsAreRecorded) {
  TuneSpec spec;
  spec.variables = defaultTuneVariables();
  spec.algorithm = "GN_CRS2_LM";
  spec.budget = 60;
  spec.seed = 7;
  ResultsDatabase db = ResultsDatabase::open(path("t.db"));
  TuningStore store(db);
  const int64_t id = store.ensureTuning({"synthetic", "hash", spec.algorithm, "bowl", variablesJson(spec.variables)});
  const TuneResult a = runTuneDriver(spec, {5, 20, 2}, bowl, [&](int index, const TuneEvaluation& e) {
    store.recordEvaluation(id, index, "{}", e.objective, e.falls, e.runs);
  });
  store.finish(id, "done", a.best, static_cast<int>(a.evaluations.size()));
  const TuneResult b = runTuneDriver(spec, {5, 20, 2}, bowl);
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (size_t i = 0; i < a.evaluations.size(); ++i) EXPECT_EQ(a.evaluations[i].values, b.evaluations[i].values) << i;
  spec.seed = 8;
  const TuneResult c = runTuneDriver(spec, {5, 20, 2}, bowl);
  EXPECT_NE(a.evaluations.back().values, c.evaluations.back().values) << "another seed, another sequence";

  const QueryResult rows = db.query("SELECT COUNT(*), MIN(idx), MAX(idx) FROM tune_evaluations WHERE tuning_id = " + std::to_string(id));
  EXPECT_EQ(rows.rows[0][0].text, std::to_string(a.evaluations.size()));
  EXPECT_EQ(rows.rows[0][1].text, "0");
  const QueryResult best = db.query("SELECT status, best_evaluation FROM tunings WHERE id = " + std::to_string(id));
  EXPECT_EQ(best.rows[0][0].text, "done");
  EXPECT_EQ(best.rows[0][1].text, std::to_string(a.best));
  const QueryResult lowest = db.query("SELECT idx FROM tune_evaluations ORDER BY objective, idx LIMIT 1");
  EXPECT_EQ(lowest.rows[0][0].text, std::to_string(a.best));
}

TEST_F(TuneTest, SpecDefaultsAndOneLineErrors) {
  const std::string plain = write("p.yaml", "name: p\n");
  const TuneSpec d = parseTuneSpec(loadExperiment(plain), plain);
  ASSERT_EQ(d.variables.size(), 3u);
  EXPECT_EQ(d.variables[0].key, "stabilizer.dcm.kp");
  EXPECT_EQ(d.objective.metric, "dcm_error_rms_m");
  EXPECT_EQ(d.algorithm, "LN_BOBYQA");
  const std::string f = path("e.yaml");
  EXPECT_EQ(specError("tune: {budgt: 3}\n"),
            f + ": unknown key 'tune.budgt' (expected one of: algorithm, budget, fall_penalty, objective, seed, variables)");
  EXPECT_EQ(specError("tune: {algorithm: LN_FOO}\n").rfind(f + ": key 'tune.algorithm': expected 'LN_BOBYQA', 'LN_SBPLX'", 0), 0u);
  EXPECT_EQ(specError("tune: {variables: {stabilizer.dcm.kp: {low: 0, high: 10, log: true}}, algorithm: LN_SBPLX}\n"),
            f + ": key 'tune.variables.stabilizer.dcm.kp': expected low > 0 with log: true, got 0");
  EXPECT_EQ(specError("tune: {variables: {stabilizer.dcm.kp: {low: -1, high: 10}}, algorithm: LN_SBPLX}\n").rfind(
                f + ": key 'tune.variables.stabilizer.dcm.kp': expected bounds within the key's domain [0, ", 0),
            0u);
  EXPECT_EQ(specError("tune: {variables: {gait.footsteps: {low: 1, high: 2}}, algorithm: LN_SBPLX}\n"),
            f + ": key 'tune.variables.gait.footsteps': expected a numeric experiment key such as stabilizer.dcm.kp");
  EXPECT_EQ(specError("tune: {variables: {stabilizer.dcm.kp: {low: 1, high: 10}}}\n"),
            f + ": key 'tune.algorithm': expected an algorithm other than LN_BOBYQA for one variable (LN_BOBYQA needs 2 or more)");
  EXPECT_EQ(specError("tune: {objective: {metric: wall_time_s}}\n").rfind(f + ": key 'tune.objective.metric': expected a numeric run metric that is not a timing", 0), 0u);
  EXPECT_EQ(specError("tune: {objective: {aggregate: median}}\n"), f + ": key 'tune.objective.aggregate': expected 'mean' or 'max', got median");
  EXPECT_EQ(specError("tune: {objective: {scenes: {scene.step_hieght_m: [0.1]}}}\n"),
            f + ": key 'tune.objective.scenes.scene.step_hieght_m': expected an experiment key such as scene.step_height_m");
  EXPECT_EQ(specError("tune: {budget: 0}\n"), f + ": key 'tune.budget': expected an integer in [1, 100000], got 0");
  EXPECT_EQ(specError("tune: {budget: forty}\n"), f + ": key 'tune.budget': expected an integer, got 'forty'");
  EXPECT_EQ(specError("tune: {objective: {metrc: x}}\n"),
            f + ": unknown key 'tune.objective.metrc' (expected one of: aggregate, metric, push_limit, scenes)");
  EXPECT_EQ(specError("tune: {fall_penalty: -1}\n"), f + ": key 'tune.fall_penalty': expected a number in [0, 1e+06], got -1");
  EXPECT_EQ(specError("tune: {variables: [stabilizer.dcm.kp]}\n"), f + ": key 'tune.variables': expected a map, got a list");

  // Command line: an axis or a tune variable is refused before the database exists.
  TuneOptions o;
  o.experiment_path = kFig4;
  o.db_path = path("never.db");
  o.executable = stairlabBinary();
  o.overrides = {"scene.step_height_m=0.1,0.2"};
  EXPECT_EQ(runTuneCommand(o), 2);
  o.overrides = {"stabilizer.dcm.kp=3"};
  EXPECT_EQ(runTuneCommand(o), 2);
  o.overrides = {};
  o.algorithm = "LN_NOPE";
  EXPECT_EQ(runTuneCommand(o), 2);
  EXPECT_FALSE(fs::exists(path("never.db")));
}

// --algorithm and --budget replace the file's values before any check: a one-variable tuning
// runs with --algorithm LN_SBPLX, a file's budget 0 with --budget 3; an error from a value the
// command line gave names its option.
TEST_F(TuneTest, CommandLineAlgorithmAndBudgetAreTheValuesChecked) {
  const std::string file = write("one.yaml", "name: one\ntune: {variables: {stabilizer.dcm.kp: {low: 1, high: 10}}, budget: 0}\n");
  const ExperimentConfig config = loadExperiment(file);
  const TuneSpec spec = parseTuneSpec(config, file, {"LN_SBPLX", 3, ""});
  EXPECT_EQ(spec.algorithm, "LN_SBPLX");
  EXPECT_EQ(spec.budget, 3);
  const auto error = [&](const TuneCommandLine& command_line) {
    try {
      parseTuneSpec(config, file, command_line);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error({"LN_BOBYQA", 3, ""}),
            "command line: option '--algorithm': expected an algorithm other than LN_BOBYQA for one variable (LN_BOBYQA "
            "needs 2 or more)");
  EXPECT_EQ(error({"LN_SBPLX", 0, ""}), "command line: option '--budget': expected a number of evaluations in [1, 100000], got 0");
  EXPECT_EQ(error({"LN_SBPLX", -4, ""}), "command line: option '--budget': expected a number of evaluations in [1, 100000], got -4");
  EXPECT_EQ(error({"LN_SBPLX", std::nullopt, ""}), file + ": key 'tune.budget': expected an integer in [1, 100000], got 0");
  EXPECT_EQ(error({"", 3, ""}), file + ": key 'tune.algorithm': expected an algorithm other than LN_BOBYQA for one variable "
                                   "(LN_BOBYQA needs 2 or more)");
  EXPECT_EQ(error({"GN_NOPE", 3, ""}).rfind("command line: option '--algorithm': expected one of LN_BOBYQA, ", 0), 0u);

  // The binary: --budget 0 is refused in one line (it once meant "the file's 40"), nothing written.
  ASSERT_EQ(access(stairlabBinary().c_str(), X_OK), 0) << stairlabBinary() << " missing: build the stairlab target first";
  const std::string db = path("never.db"), log = path("budget.log");
  const int status = std::system((stairlabBinary() + " tune " + kFig4 + " --db " + db + " --budget 0 2> " + log).c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "stairlab: command line: option '--budget': expected a number of evaluations in [1, 100000], got 0\n");
  EXPECT_FALSE(fs::exists(db));
}

// A tuning's scenes and runs are bounded before anything runs: a scene list of at most 1000
// values, and at most 10^6 runs in all (every evaluation runs every scene).
TEST_F(TuneTest, ScenesAndRunsAreBounded) {
  std::string heights = "[0.1";
  for (int i = 1; i <= 1000; ++i) heights += ", 0.1";
  const std::string f = path("e.yaml");
  EXPECT_EQ(specError("tune: {objective: {scenes: {scene.step_height_m: " + heights + "]}}}\n"),
            f + ": key 'tune.objective.scenes.scene.step_height_m': expected a list of at most 1000 values, got 1001");
  TuneOptions o;
  o.experiment_path = write("many.yaml", "name: many\ntune: {objective: {scenes: {scene.step_height_m: "
                                         "\"linspace(0.1, 0.18, 11)\"}}, budget: 100000}\n");
  o.db_path = path("never.db");
  o.executable = stairlabBinary();
  testing::internal::CaptureStderr();
  EXPECT_EQ(runTuneCommand(o), 2);
  EXPECT_EQ(testing::internal::GetCapturedStderr(),
            "stairlab: " + o.experiment_path + ": key 'tune.budget': expected at most 1000000 runs in all, got 100000 "
                                               "evaluations x 11 scenes\n");
  o.budget = 90909;
  testing::internal::CaptureStderr();
  EXPECT_EQ(runTuneCommand(o), 2);
  EXPECT_EQ(testing::internal::GetCapturedStderr(),
            "stairlab: command line: option '--budget': expected at most 1000000 runs in all, got 90909 evaluations x 11 "
            "scenes\n")
      << "90909 + 2 evaluations of 11 scenes are 1000021 runs";
  EXPECT_FALSE(fs::exists(path("never.db")));
}

std::string bytesOf(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A database that is not a stairlab one (user_version 2, a foreign experiments table) or fails
// SQLite's quick_check is refused before tune writes anything: no tunings tables, no `failed`
// row, the file byte-identical with no -wal beside it.
TEST_F(TuneTest, ADatabaseThatIsNotAnIntactStairlabOneIsNotWritten) {
  const std::string foreign = path("foreign.db");
  ASSERT_EQ(std::system(("python3 -c \"import sqlite3; c = sqlite3.connect('" + foreign +
                         "'); c.execute('PRAGMA user_version = 2'); c.execute('CREATE TABLE experiments (x)'); c.commit()\"")
                            .c_str()),
            0);
  const std::string corrupt = path("corrupt.db");
  {
    ResultsDatabase db = ResultsDatabase::open(corrupt);
    const int64_t e = db.ensureExperiment({"c", "c.yaml", "name: c\n", ""});
    for (int i = 0; i < 40; ++i) {
      const RunClaim claim = db.claimRun(e, std::to_string(100 + i), "{}", 0, false);
      db.finishRun(claim.run_id, "{\"params\": {\"stabilizer.dcm.kp\": \"5\"}, \"metrics\": {\"dcm_error_rms_m\": 0.01}}");
    }
  }
  {
    const int page = std::stoi(ResultsDatabase::openReadOnly(corrupt)
                                   .query("SELECT rootpage FROM sqlite_master WHERE name = 'metrics'")
                                   .rows.at(0)
                                   .at(0)
                                   .text);
    std::string bytes = bytesOf(corrupt);
    ASSERT_GT(bytes.size(), static_cast<size_t>(page) * 4096);
    std::fill(bytes.begin() + (page - 1) * 4096, bytes.begin() + page * 4096, '\xff');
    std::ofstream(corrupt, std::ios::binary) << bytes;
  }
  for (const std::string& db : {foreign, corrupt}) {
    SCOPED_TRACE(db);
    const std::string before = bytesOf(db);
    TuneOptions o;
    o.experiment_path = kFig4;
    o.db_path = db;
    o.executable = stairlabBinary();
    o.budget = 1;
    testing::internal::CaptureStderr();
    EXPECT_EQ(runTuneCommand(o), 2);
    const std::string log = testing::internal::GetCapturedStderr();
    EXPECT_EQ(log.rfind("stairlab: " + db + ": " + (db == foreign ? "not a stairlab results database (table 'experiments'"
                                                                  : "fails SQLite's integrity check ("),
                        0),
              0u)
        << log;
    EXPECT_EQ(bytesOf(db), before);
    EXPECT_FALSE(fs::exists(db + "-wal"));
  }
}

TEST_F(TuneTest, EveryShippedExperimentHasAValidTuneSpec) {
  for (const auto& entry : fs::directory_iterator(std::string(STAIRLAB_SOURCE_DIR) + "/experiments")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(parseTuneSpec(loadExperiment(entry.path().string()), entry.path().string()));
  }
  const std::string heights = std::string(STAIRLAB_SOURCE_DIR) + "/experiments/tune-step-heights.yaml";
  const TuneSpec spec = parseTuneSpec(loadExperiment(heights), heights);
  ASSERT_EQ(spec.objective.scenes.size(), 1u);
  EXPECT_EQ(spec.objective.scenes[0].second, "0.10,0.15,0.20");
  EXPECT_EQ(spec.variables.size(), 3u);
}

TEST_F(TuneTest, ObjectiveAggregatesScenesWithTheFallPenalty) {
  EXPECT_DOUBLE_EQ(runValue(0.01, false, 1.0), 0.01);
  EXPECT_DOUBLE_EQ(runValue(0.3, true, 1.0), 1.3);
  EXPECT_DOUBLE_EQ(runValue(std::nan(""), true, 2.0), 2.0);
  EXPECT_DOUBLE_EQ(aggregateValues("mean", {1.0, 2.0, 6.0}), 3.0);
  EXPECT_DOUBLE_EQ(aggregateValues("max", {1.0, 2.0, 6.0}), 6.0);
}

// (idx, params_json, objective) of every evaluation of the database's one tuning.
std::vector<std::string> evaluations(const std::string& db_path) {
  ResultsDatabase db = ResultsDatabase::openReadOnly(db_path);
  std::vector<std::string> out;
  for (const auto& row : db.query("SELECT idx, params_json, objective, falls, runs FROM tune_evaluations ORDER BY idx").rows)
    out.push_back(row[0].text + " " + row[1].text + " " + row[2].text + " " + row[3].text + "/" + row[4].text);
  return out;
}

// run id -> ended_at of the done runs.
std::map<std::string, std::string> doneRuns(const std::string& db_path) {
  ResultsDatabase db = ResultsDatabase::openReadOnly(db_path);
  std::map<std::string, std::string> out;
  for (const auto& row : db.query("SELECT id, ended_at FROM runs WHERE status = 'done'").rows) out[row[0].text] = row[1].text;
  return out;
}

// How often each "derived from scene.step_height_m" line stands in `text`.
std::map<std::string, int> derivationLines(const std::string& text) {
  std::map<std::string, int> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.find("(derived from scene.step_height_m = ") != std::string::npos) ++lines[line];
  return lines;
}

// What the gait derives from each scene is printed once per distinct line (6 lines a rise above
// the paper's), not again for every evaluation, nor for the best point and the file's values
// read back at the end: here before, 7 times each (3 evaluations + 2 + 2).
TEST_F(TuneTest, SceneDerivationIsPrintedOncePerDistinctScene) {
  const TuneOptions o =
      tuneOptions(smallTune("rises.yaml", "name: rises\nscene: {num_steps: 1}\n", "0.3", "[0.19, 0.2]", 3), "rises.db");
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int code = runTuneCommand(o);
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  ASSERT_EQ(code, 0) << err;
  EXPECT_NE(out.find("3 evaluations"), std::string::npos) << out;
  const std::map<std::string, int> lines = derivationLines(err);
  int low = 0, high = 0;
  for (const auto& [line, count] : lines) {
    EXPECT_EQ(count, 1) << line;
    low += line.find("scene.step_height_m = 0.19") != std::string::npos;
    high += line.find("scene.step_height_m = 0.2 ") != std::string::npos ||
            line.find("scene.step_height_m = 0.2:") != std::string::npos;
  }
  // Per rise: swing apex, CoM lift before and after, both setbacks, chest lean.
  EXPECT_EQ(low, 6) << err;
  EXPECT_EQ(high, 6) << err;
  EXPECT_EQ(lines.size(), 12u) << err;
}

TEST_F(TuneTest, KilledTuningResumesWithoutRunningFinishedEvaluationsAgain) {
  ASSERT_EQ(access(stairlabBinary().c_str(), X_OK), 0) << stairlabBinary() << " missing: build the stairlab target first";
  // Two scenes per evaluation (two rises), kp and kz tuned, 0.5 s of simulation a run.
  const std::string file = smallTune("small.yaml",
                                     "name: small-tune\nscene: {file: " + std::string(STAIRLAB_SOURCE_DIR) +
                                         "/assets/scenes/airbus-staircase.yaml, num_steps: 1}\n",
                                     "0.5", "[0.10, 0.15]", 6);
  TuneOptions o = tuneOptions(file, "killed.db");
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(path("killed.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    _exit(runTuneCommand(o));
  }
  // Kill it once two evaluations are recorded.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  size_t recorded = 0;
  while (std::chrono::steady_clock::now() < deadline && recorded < 2) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    try {
      if (fs::exists(o.db_path)) recorded = evaluations(o.db_path).size();
    } catch (const std::exception&) {
    }
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_GE(recorded, 2u) << "the tuning recorded no two evaluations within 60 s";
  const std::vector<std::string> before = evaluations(o.db_path);
  ASSERT_LT(before.size(), 6u) << "killed too late to test a resume";
  const std::map<std::string, std::string> done_before = doneRuns(o.db_path);
  EXPECT_GE(done_before.size(), 4u);  // two evaluations of two scenes

  const std::string log = path("resumed.log");
  std::fflush(nullptr);
  const pid_t again = fork();
  if (again == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    _exit(runTuneCommand(o));
  }
  waitpid(again, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << std::ifstream(log).rdbuf();
  const std::vector<std::string> after = evaluations(o.db_path);
  ASSERT_GT(after.size(), before.size());
  for (size_t i = 0; i < before.size(); ++i) EXPECT_EQ(after[i], before[i]) << "evaluation " << i << " replayed differently";
  const std::map<std::string, std::string> done_after = doneRuns(o.db_path);
  for (const auto& [id, ended] : done_before) {
    ASSERT_TRUE(done_after.count(id)) << "run " << id;
    EXPECT_EQ(done_after.at(id), ended) << "run " << id << " was run again";
  }
  {
    ResultsDatabase db = ResultsDatabase::openReadOnly(o.db_path);
    EXPECT_EQ(db.query("SELECT status FROM tunings").rows.at(0).at(0).text, "done");
    EXPECT_EQ(db.query("SELECT COUNT(*) FROM tunings").rows.at(0).at(0).text, "1");
  }

  // An uninterrupted tuning gives the same sequence of evaluations.
  o.db_path = path("straight.db");
  std::fflush(nullptr);
  const pid_t straight = fork();
  if (straight == 0) {
    const int fd = open(path("straight.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    _exit(runTuneCommand(o));
  }
  waitpid(straight, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(evaluations(o.db_path), after);
}

}  // namespace
}  // namespace stairlab
