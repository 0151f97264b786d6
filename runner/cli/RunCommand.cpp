// `stairlab run EXPERIMENT [key=value ...] | --resolved FILE|-  [--json] [--trace FILE] [--out FILE]`:
// one closed-loop experiment (stand, walk to and climb the stairs), its metrics printed.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "runner/cli/Command.h"
#include "runner/common/ExitCode.h"
#include "runner/common/Json.h"
#include "runner/common/OutputFields.h"
#include "runner/common/OutputFile.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/ResolvedConfig.h"
#include "runner/sim/ClosedLoop.h"

namespace stairlab {
namespace {

struct RunOptions {
  std::string experiment_path;
  std::vector<std::string> overrides;
  std::string resolved;  // a resolved config written by `stairlab sweep` (FILE, or - for stdin)
  bool json = false;
  std::string trace_path;
  std::string out_path;
};

int commandRun(const RunOptions& o) {
  if (o.resolved.empty() == o.experiment_path.empty()) {
    std::fprintf(stderr, "stairlab: command line: run: expected an experiment file or --resolved FILE|-, not both\n");
    return kExitBadInput;
  }
  if (!o.resolved.empty() && !o.overrides.empty()) {
    std::fprintf(stderr, "stairlab: command line: run --resolved: overrides are not allowed (the config is complete)\n");
    return kExitBadInput;
  }
  requireFilePath("--out", o.out_path);
  requireFilePath("--trace", o.trace_path);
  requireOneStdout("--out", o.out_path, "--trace", o.trace_path);
  const ExperimentConfig experiment =
      o.resolved.empty() ? loadExperiment(o.experiment_path, o.overrides) : loadResolvedConfigFile(o.resolved);
  for (const std::string& line : experiment.derived) std::fprintf(stderr, "stairlab: %s\n", line.c_str());
  ClosedLoopSetup setup = closedLoopSetup(experiment);
  setup.trace_path = o.trace_path;
  const ClosedLoopMetrics m = runClosedLoop(setup);
  JsonObject params;
  for (const auto& [key, value] : flattenedParameters(experiment)) params.add(key, value);
  JsonObject result;
  result.add("status", "done").add("experiment", experiment.name).add("params", params).add("metrics", m.toJson());
  std::FILE* printout = printoutStream({o.out_path, o.trace_path});
  if (o.json) {
    std::fprintf(printout, "%s\n", result.str().c_str());
  } else {
    // Which files ran: an asset beside the experiment wins over stairlab's own (ExperimentConfig.h).
    std::fprintf(printout, "loaded %s (robot %s, scene %s)\n", o.resolved.empty() ? o.experiment_path.c_str() : o.resolved.c_str(),
                 experiment.robot.urdf.c_str(), experiment.scene_file.empty() ? "inline" : experiment.scene_file.c_str());
    std::fprintf(printout, "%s: %s\n%s", experiment.name.c_str(), m.fell ? "fell" : "completed", fieldsText(m).c_str());
  }
  if (!o.out_path.empty()) writeOutputFile(o.out_path, result.str() + "\n");
  return 0;
}

}  // namespace

Command registerRunCommand(CLI::App& app) {
  CLI::App* run = app.add_subcommand("run", "One closed-loop experiment: stand, walk to and climb the stairs; print its metrics");
  auto o = std::make_shared<RunOptions>();
  run->add_option("experiment", o->experiment_path, "experiment file (YAML)");
  run->add_option("--resolved", o->resolved, "run a resolved config written by `stairlab sweep` (FILE, or - for stdin)");
  run->add_option("overrides", o->overrides, "overrides section.key=value, e.g. stabilizer.dcm.kp=8 scene.step_height_m=0.15");
  run->add_flag("--json", o->json, "print {status, params, metrics} as JSON");
  run->add_option("--trace", o->trace_path, "write the time series at the control rate to this CSV file");
  run->add_option("--out", o->out_path, "also write the JSON result to this file");
  return {run, [o] { return commandRun(*o); }};
}

}  // namespace stairlab
