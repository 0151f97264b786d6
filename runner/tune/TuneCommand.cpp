#include "runner/tune/TuneCommand.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "runner/common/CommandLineNumber.h"
#include "runner/common/ExitCode.h"
#include "runner/common/Json.h"
#include "runner/experiment/ResolvedConfig.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/sweep/SweepCommand.h"
#include "runner/tune/PushLimitCommand.h"
#include "runner/tune/SceneObjective.h"
#include "runner/tune/TuneDriver.h"
#include "runner/store/TuningStore.h"

namespace stairlab {
namespace {

using Clock = std::chrono::steady_clock;

constexpr size_t kMaxTuneRuns = 1000000;  // runs of a tuning in all, as a sweep's

std::string lastComponent(const std::string& key) {
  const size_t dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

std::string paramsJson(const TuneSpec& spec, const std::vector<double>& values) {
  std::string json = "{";
  for (size_t i = 0; i < values.size(); ++i)
    json += std::string(i ? ", " : "") + jsonString(spec.variables[i].key) + ": " + jsonNumber(values[i]);
  return json + "}";
}

std::string pointText(const TuneSpec& spec, const std::vector<double>& values) {
  std::string text;
  for (size_t i = 0; i < values.size(); ++i)
    text.append(i ? " " : "").append(lastComponent(spec.variables[i].key)).append("=").append(jsonNumber(values[i]));
  return text;
}

// The command line's words: fixed key=value overrides only (the scenes are the objective's), none
// of them a tune variable.
void checkOverrides(const std::vector<std::string>& overrides, const TuneSpec& spec) {
  for (const std::string& word : overrides) {
    const size_t eq = word.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument("command line: '" + word + "': expected key=value");
    const std::string key = word.substr(0, eq), value = word.substr(eq + 1);
    if (value.find(',') != std::string::npos || value.find('(') != std::string::npos || value.rfind('[', 0) == 0)
      throw std::invalid_argument("command line: key '" + key + "': expected one value (the scenes of a tuning are "
                                  "tune.objective.scenes), got '" + value + "'");
    if (key.rfind("sweep.", 0) == 0)
      throw std::invalid_argument("command line: key '" + key + "': expected an experiment key (a tuning runs no sweep)");
    for (const TuneVariable& v : spec.variables)
      if (v.key == key)
        throw std::invalid_argument("command line: key '" + key + "': expected a key that is not a tune variable "
                                    "(its start is the experiment's value)");
  }
}

// The experiment's value of each variable.
std::vector<double> fileValues(const ExperimentConfig& config, const TuneSpec& spec) {
  const auto params = flattenedParameters(config);
  std::vector<double> values;
  for (const TuneVariable& v : spec.variables)
    for (const auto& [key, text] : params)
      if (key == v.key) values.push_back(std::stod(text));
  return values;
}

// "paper" when the file's values are the defaults (the paper's), else "file".
std::string baselineName(const TuneSpec& spec, const std::vector<double>& values) {
  ExperimentConfig defaults;
  const std::vector<double> paper = fileValues(defaults, spec);
  return paper == values ? "paper" : "file";
}

void printComparison(const TuneSpec& spec, const std::string& baseline_name, const SceneEvaluation& baseline,
                     const SceneEvaluation& best, int best_index) {
  std::printf("\n%-32s %14s %14s\n", "variable", baseline_name.c_str(), ("best (#" + std::to_string(best_index) + ")").c_str());
  for (size_t i = 0; i < spec.variables.size(); ++i)
    std::printf("%-32s %14s %14s\n", spec.variables[i].key.c_str(), jsonNumber(baseline.evaluation.values[i]).c_str(),
                jsonNumber(best.evaluation.values[i]).c_str());
  std::printf("%-32s %14.6g %14.6g\n", "objective", baseline.evaluation.objective, best.evaluation.objective);
  const std::string& m = spec.objective.metric;
  const bool push = spec.objective.pushLimit();
  std::printf("\n%s per %s\n%-32s %14s %5s %14s %5s\n", m.c_str(),
              push ? "direction and noise seed (fell: 1 when the unpushed run fell)" : "scene (fell: 1 after a fall)",
              push ? "push" : "scene", baseline_name.c_str(),
              "fell", "best", "fell");
  for (size_t i = 0; i < baseline.runs.size() && i < best.runs.size(); ++i)
    std::printf("%-32s %14.6g %5d %14.6g %5d\n", baseline.runs[i].scene.c_str(), baseline.runs[i].metric, baseline.runs[i].fell,
                best.runs[i].metric, best.runs[i].fell);
  std::printf("(%s: %s; best: run ids", m.c_str(), baseline_name == "paper" ? "the paper's gains" : "the file's values");
  for (const SceneRun& r : best.runs) std::printf(" %lld", static_cast<long long>(r.run_id));
  std::printf("; `stairlab rerun DB RUN_ID` reproduces one)\n");
}

// One evaluation: the push limits (push objective) or the runs on the objective's scenes.
int evaluate(const SceneObjectiveSetup& setup, const std::vector<double>& values, ResultsDatabase& db, int64_t experiment,
             SceneEvaluation& out) {
  return setup.spec.objective.pushLimit() ? evaluatePushLimits(setup, values, db, experiment, out)
                                          : evaluateOnScenes(setup, values, db, experiment, out);
}

int tune(const TuneOptions& options) {
  const auto t0 = Clock::now();
  if (options.experiment_path.empty()) throw std::invalid_argument("tune: expected an experiment file");
  if (options.db_path.empty()) throw std::invalid_argument("command line: --db: expected a results database path");
  requireJobCount("--jobs", options.jobs);
  checkRunTimeout(options.run_timeout_s);

  // Everything is validated before the database is opened.
  const ExperimentConfig configured = loadExperiment(options.experiment_path, options.overrides);
  TuneSpec checked = parseTuneSpec(configured, options.experiment_path, {options.algorithm, options.budget, options.objective_metric});
  checkOverrides(options.overrides, checked);
  if (checked.objective.pushLimit()) checkPushLimitOverrides(options.overrides);
  const SceneObjectiveSetup setup{experimentRuns(options.experiment_path, options.overrides, options.jobs, options.executable,
                                                 options.run_timeout_s, options.db_path),
                                  std::move(checked)};
  const TuneSpec& spec = setup.spec;
  const std::vector<double> file_values = fileValues(configured, spec);
  std::vector<double> start;
  for (size_t i = 0; i < spec.variables.size(); ++i) start.push_back(tuneValue(spec.variables[i], file_values[i]));
  const size_t scene_runs = planEvaluation(setup, start).runs.size();
  planEvaluation(setup, file_values);
  // Every evaluation runs every scene: the budget, the best point and the file's values re-read.
  if (static_cast<double>(scene_runs) * (spec.budget + 2) > static_cast<double>(kMaxTuneRuns))
    throw std::invalid_argument((options.budget ? std::string("command line: option '--budget'")
                                                : options.experiment_path + ": key 'tune.budget'") +
                                ": expected at most " +
                                std::to_string(kMaxTuneRuns) + " runs in all, got " + std::to_string(spec.budget) +
                                " evaluations x " + std::to_string(scene_runs) + " scenes");
  if (spec.objective.pushLimit()) checkPushLimitProbes(options.experiment_path, options.overrides, spec.objective.push_limit);
  const std::string executable = sweepExecutable(setup.sweep);

  int64_t experiment = 0;
  ResultsDatabase db = openRunsDatabase(setup, configured.name, executable, experiment);
  TuningStore store(db);
  TuningRow row;
  row.experiment = configured.name;
  row.spec_hash = ResultsDatabase::runHash(tuneSpecText(spec) + "\n" + resolvedConfigJson(configured), modelFileHashes(configured));
  row.algorithm = spec.algorithm;
  row.objective = describeObjective(spec.objective, spec.fall_penalty);
  row.variables_json = variablesJson(spec.variables);
  const int64_t tuning = store.ensureTuning(row);
  std::printf("tune %s: %s, budget %d, seed %u, %s; tuning %lld in %s\n", configured.name.c_str(), spec.algorithm.c_str(),
              spec.budget, spec.seed, row.objective.c_str(), static_cast<long long>(tuning), options.db_path.c_str());
  std::fflush(stdout);

  int stop_code = kExitDone;
  const TuneObjectiveFunction objective = [&](const std::vector<double>& values, TuneEvaluation& out) {
    SceneEvaluation e;
    stop_code = evaluate(setup, values, db, experiment, e);
    if (stop_code != kExitDone) return false;
    out = e.evaluation;
    return true;
  };
  const TuneEvaluationSink sink = [&](int index, const TuneEvaluation& e) {
    store.recordEvaluation(tuning, index, paramsJson(spec, e.values), e.objective, e.falls, e.runs);
    std::printf("#%d %s: %s %.6g (falls %d/%d)\n", index, pointText(spec, e.values).c_str(),
                spec.objective.pushLimit() ? "-smallest push limit" : spec.objective.aggregate.c_str(), e.objective, e.falls,
                e.runs);
    std::fflush(stdout);
  };
  TuneResult result;
  try {
    result = runTuneDriver(spec, start, objective, sink);
  } catch (...) {
    try {
      store.finish(tuning, "failed", -1, 0);
    } catch (const ResultsDatabaseError&) {  // the storage error being reported is the one that counts
    }
    throw;
  }
  if (result.stopped) {
    const bool interrupted = stop_code == kExitInterrupted;
    store.finish(tuning, interrupted ? "interrupted" : "failed", result.best, static_cast<int>(result.evaluations.size()));
    std::fprintf(stderr, "tune: %s after %zu evaluations%s\n", interrupted ? "interrupted" : "stopped: runs failed",
                 result.evaluations.size(), interrupted ? ": rerun the same command to resume" : "");
    return stop_code;
  }
  store.finish(tuning, "done", result.best, static_cast<int>(result.evaluations.size()));
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("%s: %zu evaluations (%s), %.1f s\n", configured.name.c_str(), result.evaluations.size(), result.stop_text.c_str(),
              wall_s);
  if (result.best < 0) return kExitDone;
  // Best point and the file's own values, each on every scene (read back from the database).
  SceneEvaluation best, baseline;
  if (int code = evaluate(setup, result.evaluations[result.best].values, db, experiment, best); code != kExitDone)
    return code;
  if (int code = evaluate(setup, file_values, db, experiment, baseline); code != kExitDone) return code;
  printComparison(spec, baselineName(spec, file_values), baseline, best, result.best);
  return kExitDone;
}

}  // namespace

int runTuneCommand(const TuneOptions& options) {
  try {
    return tune(options);
  } catch (const ResultsDatabaseError& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "stairlab: %s%s\n", e.storageFailed() ? "storage failed: " : "", e.what());
    return e.storageFailed() ? kExitStorageFailed : kExitBadInput;
  } catch (const std::bad_alloc&) {
    return exitOutOfMemory();
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace stairlab
