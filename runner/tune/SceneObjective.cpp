#include "runner/tune/SceneObjective.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <yaml-cpp/yaml.h>

#include "runner/common/ExitCode.h"
#include "runner/common/Json.h"
#include "runner/store/RunQueries.h"
#include "runner/tune/PushLimit.h"

namespace stairlab {
namespace {

std::vector<std::string> evaluationArgs(const SceneObjectiveSetup& setup, const std::vector<double>& values) {
  std::vector<std::string> args = setup.fixed_overrides;
  for (size_t i = 0; i < values.size(); ++i) args.push_back(setup.spec.variables[i].key + "=" + jsonNumber(values[i]));
  for (const auto& [key, text] : setup.spec.objective.scenes) args.push_back(key + "=" + text);
  return args;
}

// "k=v k2=v2" of the scene keys (scene.step_height_m when the objective names none), as run.
std::string sceneLabel(const SceneObjectiveSetup& setup, const std::string& config_json) {
  const YAML::Node config = YAML::Load(config_json);
  std::vector<std::string> keys;
  for (const auto& [key, text] : setup.spec.objective.scenes) keys.push_back(key);
  if (keys.empty()) keys.push_back("scene.step_height_m");
  std::string label;
  for (const std::string& key : keys)
    label += (label.empty() ? "" : " ") + key + "=" + (config[key] ? config[key].Scalar() : std::string("?"));
  return label;
}

}  // namespace

double runValue(double metric, bool fell, double fall_penalty) {
  if (!fell) return metric;
  return std::isfinite(metric) ? metric + fall_penalty : fall_penalty;
}

double aggregateValues(const std::string& aggregate, const std::vector<double>& values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (aggregate == "max") return *std::max_element(values.begin(), values.end());
  double sum = 0.0;
  for (const double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

RunPlan planEvaluation(const SceneObjectiveSetup& setup, const std::vector<double>& values) {
  return planRuns(setup.base, setup.experiment_path, evaluationArgs(setup, values), PlanDetail::kConfigs, {}, 0.0,
                  setup.derivation_lines);
}

int evaluateOnScenes(const SceneObjectiveSetup& setup, const std::vector<double>& values, ResultsDatabase& db,
                     int64_t experiment, SceneEvaluation& out) {
  const RunPlan plan = planEvaluation(setup, values);
  SweepSummary summary;
  const int code = runPlannedSweep(setup.sweep, plan, db, experiment, summary);
  if (code != kExitDone) return code;
  out = SceneEvaluation{};
  out.evaluation.values = values;
  std::vector<double> contributions;
  for (const PlannedRun& run : plan.runs) {
    DoneRunMetric stored;
    if (!doneRunMetric(db, experiment, run.config_hash, setup.spec.objective.metric, stored))
      return kExitSomeRunsFailed;  // done a moment ago: cannot happen but by a concurrent edit
    SceneRun s;
    s.scene = sceneLabel(setup, run.config_json);
    s.run_id = stored.run_id;
    s.fell = stored.fell == 1.0 ? 1 : 0;
    s.metric = stored.metric;
    s.value = runValue(s.metric, s.fell != 0, setup.spec.fall_penalty);
    contributions.push_back(s.value);
    out.evaluation.falls += s.fell;
    ++out.evaluation.runs;
    out.runs.push_back(std::move(s));
  }
  out.evaluation.objective = aggregateValues(setup.spec.objective.aggregate, contributions);
  return kExitDone;
}

int evaluatePushLimits(const SceneObjectiveSetup& setup, const std::vector<double>& values, ResultsDatabase& db,
                       int64_t experiment, SceneEvaluation& out) {
  PushLimitSetup push{setup, setup.spec.objective.push_limit};
  push.fixed_overrides = evaluationArgs(setup, values);
  std::vector<PushLimitResult> limits;
  PushLimitCounts counts;
  const int code = findPushLimits(push, db, experiment, limits, counts);
  if (code != kExitDone) return code;
  out = SceneEvaluation{};
  out.evaluation.values = values;
  out.evaluation.objective = -smallestLimit(limits);
  out.evaluation.falls = counts.falls;
  out.evaluation.runs = counts.runs;
  for (const PushLimitResult& r : limits) {
    SceneRun s;
    s.scene = r.direction + " noise_seed=" + std::to_string(r.noise_seed);
    s.run_id = r.survived_run_id;
    s.fell = r.unpushed_fell ? 1 : 0;
    s.metric = r.survived_ns;
    s.value = -r.survived_ns;
    out.runs.push_back(std::move(s));
  }
  return kExitDone;
}

}  // namespace stairlab
