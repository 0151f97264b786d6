#include "runner/tune/ExperimentRuns.h"

#include <yaml-cpp/yaml.h>

namespace stairlab {

ExperimentRuns experimentRuns(const std::string& experiment_path, const std::vector<std::string>& overrides, int jobs,
                              const std::string& executable, double run_timeout_s, const std::string& db_path) {
  ExperimentRuns runs;
  runs.base = loadExperiment(experiment_path);
  runs.base.sweep = YAML::Node();
  runs.base.sweep_text.clear();
  runs.experiment_path = experiment_path;
  runs.fixed_overrides = overrides;
  runs.sweep.jobs = jobs;
  runs.sweep.executable = executable;
  runs.sweep.run_timeout_s = run_timeout_s;
  runs.sweep.db_path = db_path;
  return runs;
}

}  // namespace stairlab
