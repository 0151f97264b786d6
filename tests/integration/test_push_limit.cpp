// Pushes on the stairs (issue 22 §3): the bisection of the largest impulse survived against a
// plain monotone survival function (no simulation), the gait-placed push resolved into a Push, its
// one-line errors, `stairlab tune` accepting the push objective, and a real 2-point sweep over the
// impulse that stores two runs whose pushes were applied at the resolved time with the asked impulse.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "runner/config/StairPush.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/sweep/SweepCommand.h"
#include "runner/tune/ImpulseBisection.h"
#include "runner/tune/PushLimitCommand.h"
#include "runner/tune/TuneCommand.h"
#include "runner/tune/TuneSpec.h"
#include "stabilizer/TreadSupport.h"
#include "stabilizer/WalkingPlan.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

const std::string kPaper = std::string(STAIRLAB_SOURCE_DIR) + "/experiments/paper-airbus-staircase.yaml";

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(ImpulseBisection, BracketsTheThresholdOfAMonotoneSurvivalWithinTolerance) {
  for (const double threshold : {0.3, 7.0, 13.7, 31.99, 63.5}) {
    std::vector<double> probed;
    const auto survives = [&](double j) {
      probed.push_back(j);
      return j <= threshold;
    };
    const ImpulseLimit limit = bisectImpulse(64.0, 1.0, survives);
    EXPECT_LE(limit.survived_ns, threshold) << threshold;
    EXPECT_GT(limit.fell_ns, threshold) << threshold;
    EXPECT_LE(limit.fell_ns - limit.survived_ns, 1.0) << threshold;
    EXPECT_EQ(limit.probes, static_cast<int>(probed.size()));
    EXPECT_LE(limit.probes, ImpulseBisection::maxProbes(64.0, 1.0));
    EXPECT_EQ(probed.front(), 64.0);  // the top of the range first
    for (const double j : probed) {
      EXPECT_GT(j, 0.0);
      EXPECT_LE(j, 64.0);
    }
  }
  EXPECT_EQ(ImpulseBisection::maxProbes(64.0, 1.0), 7);  // 64, then 6 halvings to 1 N·s
}

TEST(ImpulseBisection, EndsAtOneProbeWhenTheTopIsSurvivedAndRefusesBadRanges) {
  const ImpulseLimit all = bisectImpulse(40.0, 0.5, [](double) { return true; });
  EXPECT_EQ(all.probes, 1);
  EXPECT_EQ(all.survived_ns, 40.0);
  EXPECT_TRUE(std::isinf(all.fell_ns));
  const ImpulseLimit none = bisectImpulse(40.0, 0.5, [](double) { return false; });
  EXPECT_EQ(none.survived_ns, 0.0);
  EXPECT_LE(none.fell_ns, 0.5);
  EXPECT_THROW(ImpulseBisection(10.0, 0.0), std::invalid_argument);
  EXPECT_THROW(ImpulseBisection(10.0, 20.0), std::invalid_argument);
  ImpulseBisection done(1.0, 1.0);
  done.record(false);
  EXPECT_TRUE(done.done());
  EXPECT_THROW(done.record(true), std::logic_error);
}

TEST(StairPush, ResolvesToAForceAlongItsDirectionAtThePlansTime) {
  const ExperimentConfig paper = loadExperiment(kPaper);
  const FootstepPlan plan = makeWalkingPlan(paper.scene, paper.gait);
  StairPush push;  // defaults: mid single support on the third tread, 0.1 s on the body
  EXPECT_FALSE(resolveStairPush(push, plan).has_value());  // impulse 0: no push
  push.impulse_ns = 12.0;
  const double t = singleSupportTime(plan, firstStepStandingOn(plan, 3), 0.5);
  EXPECT_NEAR(t, 9.3, 1e-12);
  const struct {
    PushDirection d;
    double x, y;
  } cases[] = {{PushDirection::kForward, 120, 0}, {PushDirection::kBackward, -120, 0}, {PushDirection::kLeft, 0, 120},
               {PushDirection::kRight, 0, -120}};
  for (const auto& c : cases) {
    push.direction = c.d;
    const auto p = resolveStairPush(push, plan);
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->time_s, t);
    EXPECT_EQ(p->duration_s, 0.1);
    EXPECT_EQ(p->link, "body");
    EXPECT_NEAR(p->force_x_n, c.x, 1e-9) << toString(c.d);
    EXPECT_NEAR(p->force_y_n, c.y, 1e-9) << toString(c.d);
    EXPECT_EQ(p->force_z_n, 0.0);
  }
  push.tread = 7;
  EXPECT_THROW(resolveStairPush(push, plan), std::invalid_argument);
}

TEST(StairPush, BadKeysGiveOneLineNamingTheKey) {
  EXPECT_NE(errorOf([] { loadExperiment(kPaper, {"simulation.plant.push_impulse_ns=5", "simulation.plant.push_tread=8"}); })
                .find("key 'simulation.plant.push_tread': expected a tread some single support of the plan stands on (0, 1, 2, "
                      "3, 4, 5), got 8"),
            std::string::npos);
  EXPECT_NE(errorOf([] { loadExperiment(kPaper, {"simulation.plant.push_direction=up"}); })
                .find("key 'simulation.plant.push_direction': expected one of 'forward', 'backward', 'left', 'right'"),
            std::string::npos);
  EXPECT_NE(errorOf([] { loadExperiment(kPaper, {"simulation.plant.push_impulse_ns=5", "simulation.duration_s=5"}); })
                .find("key 'simulation.duration_s': expected a run that lasts past the gait-placed push (it ends at 9.4 s)"),
            std::string::npos);
  EXPECT_NE(errorOf([] { loadExperiment(kPaper, {"simulation.plant.push_link=nose"}); }).find("key 'simulation.plant.push_link'"),
            std::string::npos);
  // An unpushed experiment may name any tread: the rule applies to a push only.
  EXPECT_EQ(errorOf([] { loadExperiment(kPaper, {"simulation.plant.push_tread=8"}); }), "");
  EXPECT_NE(errorOf([] { checkPushLimitOverrides({"simulation.noise_seed=3"}); }).find("key 'simulation.noise_seed'"),
            std::string::npos);
}

TEST(StairPush, TuneAcceptsThePushObjectiveAndChecksItsSection) {
  const ExperimentConfig paper = loadExperiment(kPaper);
  const TuneSpec spec = parseTuneSpec(paper, kPaper, {"", std::nullopt, kPushLimitMetric});
  EXPECT_TRUE(spec.objective.pushLimit());
  EXPECT_EQ(spec.objective.push_limit.directions, (std::vector<std::string>{"forward", "backward", "left", "right"}));
  EXPECT_NE(describeObjective(spec.objective, spec.fall_penalty).find("-smallest push_impulse_survived_ns over forward"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { parseTuneSpec(paper, kPaper, {"", std::nullopt, "no_such_metric"}); })
                .find("command line: option '--objective': expected a numeric run metric"),
            std::string::npos);
  const fs::path dir = fs::temp_directory_path() / ("stairlab-push-tune-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const auto specError = [&](const std::string& section) {
    const std::string file = (dir / "e.yaml").string();
    std::ofstream(file) << "name: e\n" << section;
    return errorOf([&] { parseTuneSpec(loadExperiment(file), file); });
  };
  EXPECT_EQ(specError("tune:\n  objective:\n    metric: push_impulse_survived_ns\n    push_limit: {directions: [left], "
                      "noise_seeds: [0, 1]}\n"),
            "");
  EXPECT_NE(specError("tune:\n  objective:\n    metric: push_impulse_survived_ns\n    push_limit: {directions: [up]}\n")
                .find("key 'tune.objective.push_limit.directions': expected forward, backward, left or right, got 'up'"),
            std::string::npos);
  EXPECT_NE(specError("tune:\n  objective:\n    metric: push_impulse_survived_ns\n    scenes: {scene.step_height_m: [0.1]}\n")
                .find("key 'tune.objective.scenes': expected no scenes with push_impulse_survived_ns"),
            std::string::npos);
  EXPECT_NE(specError("tune:\n  objective:\n    metric: push_impulse_survived_ns\n    push_limit: {max_impulse_ns: 4, "
                      "tolerance_ns: 5}\n")
                .find("key 'tune.objective.push_limit.tolerance_ns'"),
            std::string::npos);
  fs::remove_all(dir);
}

std::string stairlabBinary() { return (fs::read_symlink("/proc/self/exe").parent_path() / "stairlab").string(); }

// A 2-point sweep over the impulse: two runs, each pushed at the time the plan gives (mid single
// support of step 1, the one standing on the ground: 0.6 + 0.7 = 1.3 s) with its own impulse.
TEST(StairPushSweep, TwoImpulsesStoreTwoRunsPushedAtTheResolvedTime) {
  ASSERT_EQ(access(stairlabBinary().c_str(), X_OK), 0) << "build the stairlab target first";
  const fs::path dir = fs::temp_directory_path() / ("stairlab-push-sweep-" + std::to_string(getpid()));
  fs::create_directories(dir);
  SweepOptions o;
  o.experiment_path = kPaper;
  o.args = {"simulation.plant.push_impulse_ns=3,6", "simulation.plant.push_tread=0", "simulation.plant.push_direction=left",
            "simulation.duration_s=1.6", "scene.engine=mujoco"};
  o.db_path = (dir / "push.db").string();
  o.jobs = 2;
  o.executable = stairlabBinary();
  ASSERT_EQ(runSweepCommand(o), 0);
  ResultsDatabase db = ResultsDatabase::openReadOnly(o.db_path);
  const auto rows =
      db.query("SELECT push_impulse_ns, push_time_s, push_impulse_applied_ns, status FROM results ORDER BY push_impulse_ns").rows;
  ASSERT_EQ(rows.size(), 2u);
  const double impulses[] = {3.0, 6.0};
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(std::stod(rows[i][0].text), impulses[i]);
    EXPECT_NEAR(std::stod(rows[i][1].text), 1.3, 1e-12);
    // The 0.1 s of physics steps (MuJoCo's default rate) at impulse / 0.1 s: the asked impulse, to the steps' round-off.
    EXPECT_NEAR(std::stod(rows[i][2].text), impulses[i], 1e-9);
    EXPECT_EQ(rows[i][3].text, "done");
  }
  fs::remove_all(dir);
}

// `stairlab push-limit` and `stairlab tune --objective push_impulse_survived_ns` on a cut-down
// run (MuJoCo, the push in the first single support, 2.6 s): the limits land in push_limits, one
// row per direction and seed, each bracketed by a survived and a fallen run of the database (or
// the top of the range survived), and the tuning records its evaluation as minus the smallest.
TEST(StairPushSweep, PushLimitAndTheTuneObjectiveStoreTheirLimits) {
  ASSERT_EQ(access(stairlabBinary().c_str(), X_OK), 0) << "build the stairlab target first";
  const fs::path dir = fs::temp_directory_path() / ("stairlab-push-limit-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::vector<std::string> cut = {"simulation.plant.push_tread=0", "simulation.duration_s=2.6", "scene.engine=mujoco"};
  PushLimitOptions o;
  o.experiment_path = kPaper;
  o.overrides = cut;
  o.db_path = (dir / "limits.db").string();
  o.directions = "left,backward";
  o.seeds = "0";
  o.max_impulse_ns = 60;  // 1.6 m/s on the 38 kg robot: a fall
  o.tolerance_ns = 30;    // 60, then 30: two probes
  o.jobs = 2;
  o.executable = stairlabBinary();
  ASSERT_EQ(runPushLimitCommand(o), 0);
  {
    ResultsDatabase db = ResultsDatabase::openReadOnly(o.db_path);
    const auto rows = db.query("SELECT direction, survived_ns, fell_ns, probes, survived_run_id, fell_run_id, push_tread"
                               " FROM push_limits ORDER BY direction").rows;
    ASSERT_EQ(rows.size(), 2u);
    int bracketed = 0;
    EXPECT_EQ(rows[0][0].text, "backward");
    EXPECT_EQ(rows[1][0].text, "left");
    for (const auto& row : rows) {
      EXPECT_EQ(row[6].text, "0");
      const int probes = std::stoi(row[3].text);
      EXPECT_GE(probes, 1);
      EXPECT_LE(probes, 2);
      if (row[2].type == QueryCell::Type::kNull) {  // the top survived
        EXPECT_EQ(std::stod(row[1].text), 60.0);
        continue;
      }
      ++bracketed;
      const double survived = std::stod(row[1].text), fell = std::stod(row[2].text);
      EXPECT_LE(fell - survived, 30.0);
      const auto fell_run = db.query("SELECT fell, push_impulse_ns FROM results WHERE run_id = " + row[5].text).rows;
      ASSERT_EQ(fell_run.size(), 1u);
      EXPECT_EQ(fell_run[0][0].text, "1");
      EXPECT_EQ(std::stod(fell_run[0][1].text), fell);
    }
    EXPECT_GE(bracketed, 1) << "60 N·s should topple the robot in one direction at least";
  }
  // A push the plan cannot place is refused before the database is touched.
  PushLimitOptions bad = o;
  bad.db_path = (dir / "bad.db").string();
  bad.overrides.push_back("simulation.plant.push_tread=9");
  EXPECT_EQ(runPushLimitCommand(bad), 2);
  EXPECT_FALSE(fs::exists(bad.db_path));
  // The same command again reads every probe back: no new run.
  ResultsDatabase before = ResultsDatabase::openReadOnly(o.db_path);
  const std::string runs_before = before.query("SELECT count(*) FROM runs").rows.at(0).at(0).text;
  ASSERT_EQ(runPushLimitCommand(o), 0);
  EXPECT_EQ(ResultsDatabase::openReadOnly(o.db_path).query("SELECT count(*) FROM runs").rows.at(0).at(0).text, runs_before);

  const fs::path file = dir / "tune.yaml";
  std::ofstream(file) << "name: push-tune\ntune:\n  objective:\n    metric: push_impulse_survived_ns\n    push_limit: "
                         "{directions: [left], noise_seeds: [0], max_impulse_ns: 60, tolerance_ns: 30}\n  budget: 1\n";
  TuneOptions t;
  t.experiment_path = file.string();
  t.overrides = cut;
  t.db_path = (dir / "tune.db").string();
  t.jobs = 2;
  t.executable = stairlabBinary();
  ASSERT_EQ(runTuneCommand(t), 0);
  ResultsDatabase db = ResultsDatabase::openReadOnly(t.db_path);
  const auto evaluation = db.query("SELECT objective FROM tune_evaluations").rows;
  const auto limit = db.query("SELECT survived_ns FROM push_limits").rows;
  ASSERT_EQ(evaluation.size(), 1u);
  ASSERT_EQ(limit.size(), 1u);
  EXPECT_EQ(std::stod(evaluation[0][0].text), -std::stod(limit[0][0].text));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stairlab
