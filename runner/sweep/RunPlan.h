// The runs of a sweep, planned by the parent before anything is written: each point validated,
// resolved, given its database identity (config hash over the config and the model files) and the
// resolved-config document its child runs, so what the database stores is what ran. A sweep that
// runs streams them (RunStream): every point is validated first, then resolved and hashed only
// when the sweep is about to claim it, so memory does not grow with the number of points.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/sweep/DerivationLines.h"
#include "runner/sweep/Shard.h"

namespace stairlab {

struct PlannedRun {
  std::string description;  // "#3 stabilizer.dcm.kp=5 ..."
  std::string config_json;  // resolvedConfigJson, paths absolute (stored with the root stripped)
  std::string config_hash;  // ResultsDatabase::runHash(stored config_json, model file hashes)
  std::shared_ptr<const RunAssets> assets;  // every file the run reads, with its hash (shared)
  std::shared_ptr<const std::vector<std::pair<std::string, std::string>>> model_hashes;
  unsigned seed = 0;
  double simulated_s = 0.0;  // an upper bound of the simulated time [s]
};

struct RunPlan {
  std::string name;  // the experiment's
  std::string mode;  // the sweep mode
  std::vector<std::string> fixed_overrides;  // key=value words every run gets (the command line's)
  // kConfigs and kHashes: every planned run; kCount: the first kCountedRunsKept, descriptions only.
  std::vector<PlannedRun> runs;
  int duplicates = 0;  // points that resolved to an earlier point's config (run once); kCount: not looked for
  int points = 0;      // points of the whole sweep, every shard's
  int planned = 0;     // runs of this shard: runs.size() unless kCount
};

// How much of each point planRuns works out. kConfigs: resolved, hashed, its config kept (a sweep
// that runs); kHashes: resolved and hashed to find repeated configs, the config dropped (~8 KB a
// run); kCount: validated and counted only, as fast as the expansion (a dry run; the first point
// is still resolved and read back as its child will).
enum class PlanDetail { kConfigs, kHashes, kCount };
inline constexpr size_t kCountedRunsKept = 10;

// Expands and validates every point of the experiment's sweep and the command-line `args`.
// Throws (std::invalid_argument, YamlConfigError) on bad input; reads files, writes nothing.
// With a `shard`, every point is still validated but only the shard's points (by point index) are
// resolved, hashed and planned; a point repeating another shard's config is planned in both
// (same hash: `stairlab merge` keeps one row). With `progress_s` > 0 a line on stderr every that
// many seconds counts the points validated so far. What the gait derives from a resolved point's
// scene goes to `derivation_lines` (null: one of this plan's own), each distinct line once.
RunPlan planRuns(const std::string& experiment_path, const std::vector<std::string>& args,
                 PlanDetail detail = PlanDetail::kConfigs, const Shard& shard = {}, double progress_s = 0.0,
                 std::shared_ptr<DerivationLines> derivation_lines = nullptr);
// The same from the experiment already loaded without overrides (`base`, from experiment_path); its
// `sweep` member is the section expanded (`stairlab tune` clears it and passes its own axes).
RunPlan planRuns(const ExperimentConfig& base, const std::string& experiment_path, const std::vector<std::string>& args,
                 PlanDetail detail = PlanDetail::kConfigs, const Shard& shard = {}, double progress_s = 0.0,
                 std::shared_ptr<DerivationLines> derivation_lines = nullptr);

struct SweepPoint;

// Makes the PlannedRun of a point from its resolved config; hashes each model file once and shares
// the assets of the points that read the same files; prints what the gait derived from each
// point's scene to `derivation_lines` (null: its own). Throws std::invalid_argument naming the
// experiment file and the key when a model file cannot be read.
class PointResolver {
 public:
  explicit PointResolver(std::string experiment_path, std::shared_ptr<DerivationLines> derivation_lines = nullptr)
      : experiment_path_(std::move(experiment_path)),
        derivation_lines_(derivation_lines ? std::move(derivation_lines) : std::make_shared<DerivationLines>()) {}

  struct Files {
    std::shared_ptr<const RunAssets> assets;
    std::shared_ptr<const std::vector<std::pair<std::string, std::string>>> model;
  };
  // The hashes of the files `config` reads (computed once per distinct set of files).
  Files filesOf(const ExperimentConfig& config);
  PlannedRun resolve(const SweepPoint& point, const ExperimentConfig& config);

 private:
  class FileHashes {
   public:
    const std::string& of(const std::string& path, const std::string& source, const std::string& key);

   private:
    std::map<std::string, std::string> hashes_;
  };
  std::string experiment_path_;
  FileHashes hashes_;
  std::map<std::string, Files> files_by_key_;  // urdf, half-sitting and scene file paths -> hashes
  std::shared_ptr<DerivationLines> derivation_lines_;
};

// A sweep that runs, point by point. validate() expands and checks every point as the dry run does
// (planRuns with kCount: counts, the model files of each distinct set hashed, the first point
// read back as its child will), keeping nothing per point. forEachRun() expands again and hands
// each point of the shard, resolved and hashed, to on_run as it comes; on_run returns false to
// stop. A point whose config an earlier point of this expansion has is not handed on but counted
// (duplicates()): 16 bytes of each config hash are kept for that (one hash-set entry per point),
// the configs themselves never. Resume needs nothing more: the database is asked per claimed point.
// Call validate() and then forEachRun() once each.
class RunStream {
 public:
  RunStream(std::string experiment_path, std::vector<std::string> args, Shard shard);
  const RunPlan& validate(double progress_s = 0.0);
  void forEachRun(const std::function<bool(PlannedRun&&)>& on_run);
  int duplicates() const { return duplicates_; }

 private:
  struct HashKey {
    uint64_t high = 0, low = 0;
    bool operator==(const HashKey& o) const { return high == o.high && low == o.low; }
  };
  struct HashKeyHash {
    size_t operator()(const HashKey& k) const noexcept { return static_cast<size_t>(k.high); }
  };
  std::string experiment_path_;
  std::vector<std::string> args_;
  Shard shard_;
  ExperimentConfig base_;
  RunPlan plan_;
  std::shared_ptr<DerivationLines> derivation_lines_;  // validate() and forEachRun() print each line once
  PointResolver resolver_;
  std::unordered_set<HashKey, HashKeyHash> seen_;
  int duplicates_ = 0;
};

// The config as the database stores it: repository root stripped from every path.
std::string storedConfigJson(const PlannedRun& run);
// The resolved-config document the run's child reads on stdin.
std::string runDocument(const std::string& name, const PlannedRun& run);

// The default wall-clock limit of a run: 20 times its simulated time, plus 60 s for start-up.
double defaultRunTimeout(const PlannedRun& run);

}  // namespace stairlab
