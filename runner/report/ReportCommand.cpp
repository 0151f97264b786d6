#include "runner/report/ReportCommand.h"
#include "runner/common/DataRoot.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>

#include "runner/common/ChildProcess.h"
#include "runner/common/ExitCode.h"
#include "runner/common/Json.h"
#include "runner/common/OutputFields.h"
#include "runner/common/OutputFile.h"
#include "runner/config/ClosedLoopMetrics.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/store/RunQueries.h"

namespace stairlab {
namespace {

const std::string kScript = dataPath("runner/report/render_report.py");

}  // namespace

int runReportCommand(const ReportOptions& options) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_regular_file(options.db_path, error)) {
    std::fprintf(stderr, "stairlab report: %s: no such results database\n", options.db_path.c_str());
    return kExitBadInput;
  }
  // Held open while the script reads it: closing it last removes the -wal and -shm files that
  // reading made beside a database that had none (ResultsDatabase.h).
  std::optional<ResultsDatabase> held;
  try {
    ResultsDatabase& db = held.emplace(ResultsDatabase::openReadOnly(options.db_path));
    if (!options.experiment.empty()) {
      std::string names;
      bool found = false;
      for (const std::string& name : experimentNames(db)) {
        found = found || name == options.experiment;
        names += (names.empty() ? "" : ", ") + name;
      }
      if (!found) {
        std::fprintf(stderr, "stairlab report: command line: option '--experiment': %s holds no experiment '%s' (it holds: %s)\n",
                     options.db_path.c_str(), options.experiment.c_str(), names.empty() ? "none" : names.c_str());
        return kExitBadInput;
      }
    }
  } catch (const ResultsDatabaseError& e) {
    std::fprintf(stderr, "stairlab report: %s\n", e.what());
    return kExitBadInput;
  }
  if (fs::exists(options.out_dir, error) && !fs::is_directory(options.out_dir, error)) {
    std::fprintf(stderr, "stairlab report: command line: option '--out': '%s' is a file, expected a directory\n",
                 options.out_dir.c_str());
    return kExitBadInput;
  }
  if (access(kScript.c_str(), R_OK) != 0) {
    std::fprintf(stderr, "stairlab report: report script not found: %s\n", kScript.c_str());
    return kExitBadInput;
  }
  const std::string python = pythonWithMatplotlib();
  if (python.empty()) {
    std::fprintf(stderr, "stairlab report: python3-matplotlib is not installed: run scripts/install-deps.sh\n");
    return kExitBadInput;
  }
  fs::create_directories(options.out_dir, error);
  if (error) {
    std::fprintf(stderr, "stairlab report: %s: cannot create directory: %s\n", options.out_dir.c_str(),
                 error.message().c_str());
    return kExitStorageFailed;
  }
  JsonObject defaults;
  for (const auto& [key, text] : flattenedParameters(ExperimentConfig{})) defaults.add(key, text);
  const std::string defaults_path = (fs::path(options.out_dir) / "paper-tuning.json").string();
  writeOutputFile(defaults_path, defaults.str() + "\n");
  // The metrics' names, units and meanings: the "metrics" array of `stairlab outputs --json`.
  const std::string outputs_path = (fs::path(options.out_dir) / "outputs.json").string();
  writeOutputFile(outputs_path, "{\"metrics\": " + fieldsInfoJson<ClosedLoopMetrics>() + "}\n");
  std::vector<std::string> args = {python, kScript, "--db", options.db_path, "--out", options.out_dir, "--defaults",
                                   defaults_path, "--outputs", outputs_path};
  if (!options.experiment.empty()) args.insert(args.end(), {"--experiment", options.experiment});
  return runChildProcess(args, false, "stairlab report");
}

}  // namespace stairlab
