#include "runner/sweep/RunPlan.h"
#include "runner/common/DataRoot.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>
#include <string>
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

// Thrown through the expansion by RunStream::forEachRun's visitor when its caller says stop.
struct StopExpansion {};

}  // namespace

const std::string& PointResolver::FileHashes::of(const std::string& path, const std::string& source, const std::string& key) {
  auto found = hashes_.find(path);
  if (found != hashes_.end()) return found->second;
  try {
    return hashes_.emplace(path, sha256OfFile(path)).first->second;
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(source + ": key '" + key + "': " + e.what());
  }
}

PointResolver::Files PointResolver::filesOf(const ExperimentConfig& config) {
  const std::string files_key = config.robot.urdf + "\n" + config.robot.half_sitting + "\n" + config.scene_file;
  Files& files = files_by_key_[files_key];
  if (files.model) return files;
  auto hashes_of_model = std::make_shared<std::vector<std::pair<std::string, std::string>>>();
  hashes_of_model->emplace_back("robot.urdf", hashes_.of(config.robot.urdf, experiment_path_, "robot.urdf"));
  hashes_of_model->emplace_back("robot.half_sitting",
                                hashes_.of(config.robot.half_sitting, experiment_path_, "robot.half_sitting"));
  std::string json;  // one line of JSON
  const auto add = [&](const char* key, const std::string& path, const std::string& hash) {
    json += std::string(json.empty() ? "{" : ", ") + jsonString(key) + ": {\"path\": " + jsonString(stripSourceDir(path)) +
            ", \"sha256\": " + jsonString(hash) + "}";
  };
  add("robot.urdf", config.robot.urdf, (*hashes_of_model)[0].second);
  add("robot.half_sitting", config.robot.half_sitting, (*hashes_of_model)[1].second);
  if (!config.scene_file.empty())
    add("scene.file", config.scene_file, hashes_.of(config.scene_file, experiment_path_, "scene.file"));
  files.assets = std::make_shared<const RunAssets>(RunAssets{(*hashes_of_model)[0].second, json + "}"});
  files.model = std::move(hashes_of_model);
  return files;
}

PlannedRun PointResolver::resolve(const SweepPoint& point, const ExperimentConfig& config) {
  const Files files = filesOf(config);
  derivation_lines_->print(config.derived);  // what the gait derived from the scene (SceneDerivation.h)
  PlannedRun run;
  run.config_json = resolvedConfigJson(config);
  run.config_hash = ResultsDatabase::runHash(stripSourceDir(run.config_json), *files.model);
  run.description = describePoint(point);
  run.seed = point.seed;
  run.simulated_s = simulatedTimeBound(config);
  run.assets = files.assets;
  run.model_hashes = files.model;
  return run;
}

RunPlan planRuns(const std::string& experiment_path, const std::vector<std::string>& args, PlanDetail detail,
                 const Shard& shard, double progress_s, std::shared_ptr<DerivationLines> derivation_lines) {
  return planRuns(loadExperiment(experiment_path), experiment_path, args, detail, shard, progress_s,
                  std::move(derivation_lines));
}

RunPlan planRuns(const ExperimentConfig& base, const std::string& experiment_path, const std::vector<std::string>& args,
                 PlanDetail detail, const Shard& shard, double progress_s, std::shared_ptr<DerivationLines> derivation_lines) {
  RunPlan plan;
  plan.name = base.name;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point started = Clock::now();
  Clock::time_point next_report = started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(progress_s));
  PointResolver resolver(experiment_path, std::move(derivation_lines));
  std::set<std::string> hashes;
  // Each run's resolved config comes from the expansion itself: no experiment is loaded per point.
  const auto add_run = [&](const SweepPoint& point, const ExperimentConfig& config) {
    ++plan.points;
    if (progress_s > 0.0 && (plan.points & 1023) == 0 && Clock::now() >= next_report) {
      std::fprintf(stderr, "sweep: %d points validated (%.1f s)\n", plan.points,
                   std::chrono::duration<double>(Clock::now() - started).count());
      next_report += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(progress_s));
    }
    if (!shard.contains(point.index)) return;
    if (detail == PlanDetail::kCount && !plan.runs.empty()) {
      // Counted only: no resolved config, no hash (repeats are not looked for); the model files
      // of each distinct set are hashed, so an unreadable one is bad input now.
      resolver.filesOf(config);
      if (plan.runs.size() < kCountedRunsKept) {
        PlannedRun counted;
        counted.description = describePoint(point);
        plan.runs.push_back(std::move(counted));
      }
      ++plan.planned;
      return;
    }
    PlannedRun run = resolver.resolve(point, config);
    // Points resolving to the same config (e.g. a swept value equal to a fixed one) are one run.
    if (!hashes.insert(run.config_hash).second) {
      ++plan.duplicates;
      return;
    }
    // The first point is loaded back as its child will: a config that does not survive the trip
    // is refused here rather than in every run.
    if (plan.runs.empty()) loadResolvedConfig(runDocument(plan.name, run), experiment_path + " (resolved)");
    if (detail != PlanDetail::kConfigs) std::string().swap(run.config_json);
    plan.runs.push_back(std::move(run));
    ++plan.planned;
  };
  const SweepSpec spec = streamSweep(base, args, experiment_path, add_run);
  plan.mode = spec.mode;
  plan.fixed_overrides = spec.fixed_overrides;
  return plan;
}

RunStream::RunStream(std::string experiment_path, std::vector<std::string> args, Shard shard)
    : experiment_path_(std::move(experiment_path)), args_(std::move(args)), shard_(shard),
      base_(loadExperiment(experiment_path_)), derivation_lines_(std::make_shared<DerivationLines>()),
      resolver_(experiment_path_, derivation_lines_) {}

const RunPlan& RunStream::validate(double progress_s) {
  plan_ = planRuns(base_, experiment_path_, args_, PlanDetail::kCount, shard_, progress_s, derivation_lines_);
  return plan_;
}

void RunStream::forEachRun(const std::function<bool(PlannedRun&&)>& on_run) {
  try {
    streamSweep(base_, args_, experiment_path_, [&](const SweepPoint& point, const ExperimentConfig& config) {
      if (!shard_.contains(point.index)) return;
      PlannedRun run = resolver_.resolve(point, config);
      // 128 bits of the SHA-256 tell configs apart (a collision among 10^6 has odds ~1e-27).
      const HashKey key{std::stoull(run.config_hash.substr(0, 16), nullptr, 16),
                        std::stoull(run.config_hash.substr(16, 16), nullptr, 16)};
      if (!seen_.insert(key).second) {
        ++duplicates_;
        return;
      }
      if (!on_run(std::move(run))) throw StopExpansion{};
    });
  } catch (const StopExpansion&) {
  }
}

std::string storedConfigJson(const PlannedRun& run) { return stripSourceDir(run.config_json); }

std::string runDocument(const std::string& name, const PlannedRun& run) {
  return resolvedConfigDocument(name, run.config_json, *run.model_hashes);
}

double defaultRunTimeout(const PlannedRun& run) { return 20.0 * run.simulated_s + 60.0; }

}  // namespace stairlab
