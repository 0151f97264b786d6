#include "runner/cli/RerunCommand.h"
#include "runner/cli/Command.h"
#include "runner/common/DataRoot.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "runner/common/ExitCode.h"
#include "runner/common/Json.h"
#include "runner/common/OutputFile.h"
#include "runner/common/Sha256.h"
#include "runner/common/StorageError.h"
#include "runner/experiment/BoundedYaml.h"
#include "runner/experiment/ResolvedConfig.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/plot/PlotCommand.h"
#include "runner/replay/ReplayCommand.h"
#include "runner/sim/ClosedLoop.h"
#include "runner/config/ClosedLoopMetrics.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/store/RunQueries.h"

namespace stairlab {
namespace {

// A stored path as the run read it: the database strips the repository root.
std::string rooted(const std::string& path) {
  if (path.empty() || path[0] == '/') return path;
  return dataPath(path);
}

// The stored config_json with the repository root put back into its file-path leaves, as
// resolvedConfigJson printed it for the run.
std::string rootedConfigJson(const std::string& stored) {
  ExperimentConfig probe;
  std::vector<std::string> path_keys;
  visitLeaves(probe, "", [&](const std::string& key, auto& field, const FieldInfo& info) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, std::string>)
      if (info.domain.kind == Domain::Kind::FilePath) path_keys.push_back(key);
  });
  std::string json = stored;
  for (const std::string& key : path_keys) {
    const std::string pattern = jsonString(key) + ": \"";
    const size_t at = json.find(pattern);
    if (at == std::string::npos) continue;
    const size_t value = at + pattern.size();
    if (value < json.size() && json[value] != '/' && json[value] != '"')
      json.insert(value, dataRoot() + "/");
  }
  return json;
}

using StoredRun = StoredRunRow;

StoredRun readRun(ResultsDatabase& db, int64_t run_id) { return storedRunRow(db, run_id); }

std::map<std::string, std::pair<double, std::string>> storedMetrics(ResultsDatabase& db, int64_t run_id) {
  return storedRunMetrics(db, run_id);
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }

// The provenance lines that changed; each "what: stored -> now".
std::vector<std::string> provenanceChanges(const StoredRun& run) {
  std::vector<std::string> lines;
  const Provenance now = currentProvenance();
  const auto shortHash = [](const std::string& h) { return h.empty() ? std::string("unknown") : h.substr(0, 12); };
  if (run.git_commit != now.git_commit) lines.push_back("commit: " + shortHash(run.git_commit) + " -> " + shortHash(now.git_commit));
  if (run.binary_sha256 != now.binary_sha256)
    lines.push_back("binary sha256: " + shortHash(run.binary_sha256) + " -> " + shortHash(now.binary_sha256));
  const YAML::Node assets = loadBoundedYaml(run.assets_json, "assets_json");
  for (const auto& item : assets) {
    const std::string key = item.first.as<std::string>();
    const std::string path = item.second["path"] ? item.second["path"].Scalar() : "";
    const std::string stored = item.second["sha256"] ? item.second["sha256"].Scalar() : "";
    std::string current;
    try {
      current = sha256OfFile(rooted(path));
    } catch (const std::runtime_error&) {
      current = "missing";
    }
    if (current != stored) lines.push_back(key + " (" + path + ") sha256: " + shortHash(stored) + " -> " + shortHash(current));
  }
  return lines;
}

std::string real(double v) { return std::isnan(v) ? std::string("NULL") : jsonNumber(v); }

int rerun(const RerunOptions& o) {
  if (isStdoutPath(o.replay_path))
    throw std::invalid_argument("command line: option '--replay': expected an HTML file (its trace and run JSON go beside it), got -");
  if (isStdoutPath(o.trace_path) && (!o.plots_dir.empty() || !o.replay_path.empty()))
    throw std::invalid_argument("command line: option '--trace': - (stdout) cannot be read back by --plots or --replay: give a file");
  std::FILE* printout = printoutStream({o.trace_path});
  ResultsDatabase db = ResultsDatabase::openReadOnly(o.db_path);
  const StoredRun run = readRun(db, o.run_id);
  const std::string source = o.db_path + " run " + std::to_string(o.run_id);
  if (run.status != "done")
    throw std::invalid_argument(source + ": status '" + run.status + "': expected a done run (nothing stored to compare)");
  const auto stored = storedMetrics(db, o.run_id);
  const std::vector<std::string> changes = provenanceChanges(run);

  // The config as it ran, with the model files' hashes as they are now (a changed file is a
  // provenance change reported, not a refusal).
  const std::string config_json = rootedConfigJson(run.config_json);
  const YAML::Node config = loadBoundedYaml(config_json, source + ": config_json");
  std::vector<std::pair<std::string, std::string>> model;
  for (const char* key : {"robot.urdf", "robot.half_sitting"}) {
    const std::string path = config[key] ? config[key].Scalar() : "";
    try {
      model.emplace_back(key, sha256OfFile(path));
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument(source + ": key '" + key + "': " + e.what());
    }
  }
  const ExperimentConfig experiment = loadResolvedConfig(resolvedConfigDocument(run.experiment, config_json, model), source);
  ClosedLoopSetup setup = closedLoopSetup(experiment);
  std::string trace = o.trace_path;
  if (trace.empty() && !o.plots_dir.empty()) {
    std::filesystem::create_directories(o.plots_dir);
    trace = (std::filesystem::path(o.plots_dir) / ("run-" + std::to_string(o.run_id) + "-trace.csv")).string();
  }
  if (trace.empty() && !o.replay_path.empty())
    trace = std::filesystem::path(o.replay_path).replace_extension().string() + "-trace.csv";
  setup.trace_path = trace;
  const ClosedLoopMetrics m = runClosedLoop(setup);

  std::vector<std::string> differing;
  // Metrics the stored run lacks were added to stairlab after it ran: named, not compared, and not a
  // difference (a database of an older build reruns as reproduced when what it holds is).
  std::vector<std::string> added;
  int compared = 0, timings = 0;
  std::map<std::string, bool> seen;
  visitFields(m, [&](const char* key, const auto& value, const FieldInfo&) {
    using T = std::decay_t<decltype(value)>;
    seen[key] = true;
    if (isTimingMetric(key)) {
      ++timings;
      return;
    }
    const auto found = stored.find(key);
    if (found == stored.end()) {
      if constexpr (std::is_same_v<T, std::string> || std::is_same_v<T, int> || std::is_same_v<T, double>) added.push_back(key);
      return;
    }
    std::string now_text, stored_text;
    bool equal = false;
    if constexpr (std::is_same_v<T, std::string>) {
      now_text = value;
      stored_text = found->second.second;
      equal = found->second.second == value;
    } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, double>) {
      now_text = jsonNumber(static_cast<double>(value));
      stored_text = real(found->second.first);
      equal = sameBits(found->second.first, static_cast<double>(value));
    } else {
      return;
    }
    ++compared;
    if (!equal) differing.push_back(std::string(key) + ": stored " + stored_text + ", now " + now_text);
  });
  for (const auto& [name, value] : stored)
    if (!seen.count(name)) differing.push_back(name + ": stored " + real(value.first) + ", no longer a metric");

  std::fprintf(printout, "run %lld (%s): rerun %s\n", static_cast<long long>(o.run_id), run.experiment.c_str(),
                         m.fell ? ("fell (" + m.fall_reason + ")").c_str() : "completed");
  if (differing.empty()) {
    std::fprintf(printout, "metrics: all %d bit-identical to the stored ones (%d timing metrics not compared)\n", compared, timings);
  } else {
    std::fprintf(printout, "metrics: %zu of %d differ from the stored ones:\n", differing.size(), compared);
    for (const std::string& d : differing) std::fprintf(printout, "  %s\n", d.c_str());
  }
  if (!added.empty()) {
    std::string names;
    for (const std::string& a : added) names += (names.empty() ? "" : ", ") + a;
    std::fprintf(printout, "metrics added since the run (not stored, not compared): %s\n", names.c_str());
  }
  if (changes.empty()) {
    std::fprintf(printout, "provenance: unchanged (commit, binary, every file the run read)\n");
  } else {
    std::fprintf(printout, "provenance changed since the run:\n");
    for (const std::string& c : changes) std::fprintf(printout, "  %s\n", c.c_str());
  }
  if (!trace.empty()) std::fprintf(printout, "trace: %s\n", outputName(trace).c_str());
  std::fflush(printout);
  if (!o.plots_dir.empty()) {
    const int code = runPlotCommand({trace}, o.plots_dir, "");
    if (code != kExitDone) return code;
  }
  if (!o.replay_path.empty()) {
    // The page reads the robot, staircase and fall from a run JSON like `stairlab run --out`'s.
    const std::string run_json = std::filesystem::path(o.replay_path).replace_extension().string() + ".json";
    JsonObject params;
    for (const auto& [key, value] : flattenedParameters(experiment)) params.add(key, value);
    JsonObject result;
    result.add("status", "done").add("experiment", experiment.name).add("params", params).add("metrics", m.toJson());
    writeOutputFile(run_json, result.str() + "\n");
    const int code = runReplayCommand({trace, o.replay_path, run_json});
    if (code != kExitDone) return code;
  }
  return differing.empty() ? kExitDone : kExitSomeRunsFailed;
}

}  // namespace

int runRerunCommand(const RerunOptions& options) {
  try {
    return rerun(options);
  } catch (const StorageError& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return kExitStorageFailed;
  } catch (const std::bad_alloc&) {
    return exitOutOfMemory();
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return kExitBadInput;
  }
}

Command registerRerunCommand(CLI::App& app) {
  CLI::App* rerun_cmd = app.add_subcommand("rerun", "Run one stored run's resolved config again; compare its metrics bit for bit, name changed provenance");
  auto o = std::make_shared<RerunOptions>();
  rerun_cmd->add_option("db", o->db_path, "results database")->required();
  rerun_cmd->add_option("run_id", o->run_id, "run id (runs.id, the results view's run_id)")->required();
  rerun_cmd->add_option("--trace", o->trace_path, "write the time series to this CSV file");
  rerun_cmd->add_option("--plots", o->plots_dir, "plot the trace (DCM, ZMP) into this directory");
  rerun_cmd->add_option("--replay", o->replay_path, "write the 3-D replay page (HTML) of the run here");
  return {rerun_cmd, [o] { return runRerunCommand(*o); }};
}

}  // namespace stairlab
