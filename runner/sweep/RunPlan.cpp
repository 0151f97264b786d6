#include "runner/sweep/RunPlan.h"
#include "runner/common/DataRoot.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

#include "runner/common/Json.h"
#include "runner/common/Sha256.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/ResolvedConfig.h"
#include "runner/sweep/SweepSpec.h"

namespace stairlab {
namespace {

// The resolved config holds absolute paths under the data root (the checkout, or the installed
// share folder); storing them relative to it makes a database's hashes independent of where
// stairlab is checked out or installed.
std::string stripSourceDir(std::string text) {
  const std::string root = dataRoot() + "/";
  for (size_t at = text.find(root); at != std::string::npos; at = text.find(root, at)) text.erase(at, root.size());
  return text;
}

// Hashes each file once per sweep, however many points read it.
class FileHashes {
 public:
  const std::string& of(const std::string& path, const std::string& source, const std::string& key) {
    auto found = hashes_.find(path);
    if (found != hashes_.end()) return found->second;
    try {
      return hashes_.emplace(path, sha256OfFile(path)).first->second;
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument(source + ": key '" + key + "': " + e.what());
    }
  }

 private:
  std::map<std::string, std::string> hashes_;
};

// The simulated time of a run: its duration, or a bound of the plan's (both feet on every tread
// and the landing, plus the start and end double supports; no swing for a stand) + the 2 s a run
// stands at the end.
double simulatedTimeBound(const ExperimentConfig& c) {
  if (c.simulation.duration_s > 0.0) return c.simulation.duration_s;
  const GaitConfig& g = c.gait.plan;
  const std::string& footsteps = c.gait.footsteps;
  const int swings = footsteps == "flat" ? g.num_flat_steps + 2 : footsteps == "stand" ? 0 : 2 * c.scene.num_steps + 4;
  return g.initial_double_support_s + g.final_double_support_s + swings * (g.single_support_s + g.double_support_s) + 2.0;
}

}  // namespace

RunPlan planRuns(const std::string& experiment_path, const std::vector<std::string>& args, PlanDetail detail,
                 const Shard& shard, double progress_s) {
  return planRuns(loadExperiment(experiment_path), experiment_path, args, detail, shard, progress_s);
}

RunPlan planRuns(const ExperimentConfig& base, const std::string& experiment_path, const std::vector<std::string>& args,
                 PlanDetail detail, const Shard& shard, double progress_s) {
  RunPlan plan;
  plan.name = base.name;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point started = Clock::now();
  Clock::time_point next_report = started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(progress_s));
  FileHashes files;
  // The assets of the points that read the same files, shared.
  std::map<std::string, std::shared_ptr<const RunAssets>> assets_by_files;
  std::map<std::string, std::shared_ptr<const std::vector<std::pair<std::string, std::string>>>> model_by_files;
  std::set<std::string> hashes;
  // Each run's resolved config comes from the expansion itself: no experiment is loaded per point.
  std::set<std::string> derived_lines;
  const auto add_run = [&](const SweepPoint& point, const ExperimentConfig& config) {
    ++plan.points;
    if (progress_s > 0.0 && (plan.points & 1023) == 0 && Clock::now() >= next_report) {
      std::fprintf(stderr, "sweep: %d points validated (%.1f s)\n", plan.points,
                   std::chrono::duration<double>(Clock::now() - started).count());
      next_report += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(progress_s));
    }
    if (!shard.contains(point.index)) return;
    if (detail == PlanDetail::kCount && !plan.runs.empty()) {
      // Counted only: no resolved config, no hash (repeats are not looked for).
      if (plan.runs.size() < kCountedRunsKept) plan.runs.push_back(PlannedRun{describePoint(point)});
      ++plan.planned;
      return;
    }
    PlannedRun run;
    const std::string files_key = config.robot.urdf + "\n" + config.robot.half_sitting + "\n" + config.scene_file;
    auto& model = model_by_files[files_key];
    auto& assets = assets_by_files[files_key];
    if (!model) {
      auto hashes_of_model = std::make_shared<std::vector<std::pair<std::string, std::string>>>();
      hashes_of_model->emplace_back("robot.urdf", files.of(config.robot.urdf, experiment_path, "robot.urdf"));
      hashes_of_model->emplace_back("robot.half_sitting",
                                    files.of(config.robot.half_sitting, experiment_path, "robot.half_sitting"));
      std::string json;  // one line of JSON
      const auto add = [&](const char* key, const std::string& path, const std::string& hash) {
        json += std::string(json.empty() ? "{" : ", ") + jsonString(key) + ": {\"path\": " +
                jsonString(stripSourceDir(path)) + ", \"sha256\": " + jsonString(hash) + "}";
      };
      add("robot.urdf", config.robot.urdf, (*hashes_of_model)[0].second);
      add("robot.half_sitting", config.robot.half_sitting, (*hashes_of_model)[1].second);
      if (!config.scene_file.empty())
        add("scene.file", config.scene_file, files.of(config.scene_file, experiment_path, "scene.file"));
      assets = std::make_shared<const RunAssets>(RunAssets{(*hashes_of_model)[0].second, json + "}"});
      model = std::move(hashes_of_model);
    }
    // What the gait derived from the scene, each distinct line once (SceneDerivation.h).
    for (const std::string& line : config.derived)
      if (derived_lines.insert(line).second) std::fprintf(stderr, "stairlab: %s\n", line.c_str());
    run.config_json = resolvedConfigJson(config);
    run.config_hash = ResultsDatabase::runHash(stripSourceDir(run.config_json), *model);
    // Points resolving to the same config (e.g. a swept value equal to a fixed one) are one run.
    if (!hashes.insert(run.config_hash).second) {
      ++plan.duplicates;
      return;
    }
    run.description = describePoint(point);
    run.seed = point.seed;
    run.simulated_s = simulatedTimeBound(config);
    run.assets = assets;
    run.model_hashes = model;
    // The first point is loaded back as its child will: a config that does not survive the trip
    // is refused here rather than in every run.
    if (plan.runs.empty()) loadResolvedConfig(runDocument(plan.name, run), experiment_path + " (resolved)");
    if (detail != PlanDetail::kConfigs) std::string().swap(run.config_json);
    plan.runs.push_back(std::move(run));
    ++plan.planned;
  };
  const SweepSpec spec = expandSweep(base, args, experiment_path, add_run);
  plan.mode = spec.mode;
  plan.fixed_overrides = spec.fixed_overrides;
  return plan;
}

std::string storedConfigJson(const PlannedRun& run) { return stripSourceDir(run.config_json); }

std::string runDocument(const std::string& name, const PlannedRun& run) {
  return resolvedConfigDocument(name, run.config_json, *run.model_hashes);
}

double defaultRunTimeout(const PlannedRun& run) { return 20.0 * run.simulated_s + 60.0; }

}  // namespace stairlab
