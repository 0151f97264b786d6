#include "runner/report/ReportCommand.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "runner/common/ChildProcess.h"
#include "runner/common/ExitCode.h"
#include "runner/common/Json.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/store/ResultsDatabase.h"

namespace stairlab {
namespace {

const std::string kScript = std::string(STAIRLAB_SOURCE_DIR) + "/runner/report/render_report.py";

}  // namespace

int runReportCommand(const ReportOptions& options) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_regular_file(options.db_path, error)) {
    std::fprintf(stderr, "stairlab report: %s: no such results database\n", options.db_path.c_str());
    return kExitBadInput;
  }
  try {
    ResultsDatabase::openReadOnly(options.db_path);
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
  writeFileAtomically(defaults_path, defaults.str() + "\n");
  return runChildProcess({python, kScript, "--db", options.db_path, "--out", options.out_dir, "--defaults", defaults_path},
                         false, "stairlab report");
}

}  // namespace stairlab
