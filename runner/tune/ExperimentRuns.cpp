#include "runner/tune/ExperimentRuns.h"

#include <filesystem>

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

ResultsDatabase openRunsDatabase(const ExperimentRuns& runs, const std::string& name, const std::string& executable,
                                 int64_t& experiment) {
  const std::string& db_path = runs.sweep.db_path;
  ResultsDatabase::checkBeforeWriting(db_path);
  const std::filesystem::path parent = std::filesystem::path(db_path).parent_path();
  if (!parent.empty() && !std::filesystem::exists(parent)) std::filesystem::create_directories(parent);
  ResultsDatabase db = ResultsDatabase::open(db_path);
  db.setProvenance(currentProvenance(executable));
  ExperimentInfo info;
  info.name = name;
  info.file_path = runs.experiment_path;
  info.file_content = readExperimentText(runs.experiment_path);
  experiment = db.ensureExperiment(info);
  return db;
}

}  // namespace stairlab
