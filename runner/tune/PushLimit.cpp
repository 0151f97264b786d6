#include "runner/tune/PushLimit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "runner/common/ExitCode.h"
#include "runner/common/JoinWords.h"
#include "runner/common/Json.h"
#include "runner/config/StairPush.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/store/RunQueries.h"
#include "runner/sweep/RunPlan.h"
#include "runner/tune/ImpulseBisection.h"

namespace stairlab {
namespace {

constexpr const char* kImpulseKey = "simulation.plant.push_impulse_ns";
constexpr const char* kDirectionKey = "simulation.plant.push_direction";
constexpr const char* kSeedKey = "simulation.noise_seed";

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& what) {
  throw YamlConfigError(source + ": key '" + key + "': " + what);
}

bool parseSeed(const std::string& text, unsigned& seed) {
  if (text.empty() || text.size() > 9 || !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  seed = static_cast<unsigned>(std::stoul(text));
  return true;
}

// One batch of runs (the probes of one round) as a sweep: each planned on its own, then run together.
struct Batch {
  RunPlan plan;
  void add(const PushLimitSetup& setup, std::vector<std::string> words) {
    std::vector<std::string> args = setup.fixed_overrides;
    args.insert(args.end(), words.begin(), words.end());
    RunPlan one = planRuns(setup.base, setup.experiment_path, args, PlanDetail::kConfigs, {}, 0.0, setup.derivation_lines);
    std::string label;  // the probe's own words, for the progress line
    for (const std::string& w : words) {
      if (!label.empty()) label.push_back(' ');
      label.append(w, w.rfind('.', w.find('=')) + 1, std::string::npos);
    }
    for (PlannedRun& r : one.runs) {
      r.description = std::to_string(plan.runs.size());
      r.description.insert(0, 1, '#');
      r.description.append(1, ' ').append(label);
      plan.runs.push_back(std::move(r));
    }
    plan.points = plan.planned = static_cast<int>(plan.runs.size());
  }
};

struct Bisection {
  std::string direction;
  unsigned seed = 0;
  ImpulseBisection search;
  bool unpushed_fell = false;
  int64_t survived_run = 0, fell_run = 0;
};

}  // namespace

void checkPushLimitSpec(const PushLimitSpec& spec, const std::string& source, const std::string& prefix) {
  if (spec.directions.empty()) fail(source, prefix + ".directions", "expected at least one of forward, backward, left, right");
  for (const std::string& d : spec.directions) {
    PushDirection parsed;
    if (!parse(d, parsed)) fail(source, prefix + ".directions", "expected forward, backward, left or right, got '" + d + "'");
    if (std::count(spec.directions.begin(), spec.directions.end(), d) > 1)
      fail(source, prefix + ".directions", "expected each direction once, got '" + d + "' twice");
  }
  if (spec.noise_seeds.empty()) fail(source, prefix + ".noise_seeds", "expected at least one seed");
  for (const std::string& s : spec.noise_seeds) {
    unsigned seed;
    if (!parseSeed(s, seed)) fail(source, prefix + ".noise_seeds", "expected non-negative integers, got '" + s + "'");
    if (std::count(spec.noise_seeds.begin(), spec.noise_seeds.end(), s) > 1)
      fail(source, prefix + ".noise_seeds", "expected each seed once, got '" + s + "' twice");
  }
  if (!(spec.max_impulse_ns > 0.0 && spec.max_impulse_ns <= 1000.0))
    fail(source, prefix + ".max_impulse_ns", "expected an impulse in (0, 1000] N·s, got " + jsonNumber(spec.max_impulse_ns));
  if (!(spec.tolerance_ns > 0.0 && spec.tolerance_ns <= spec.max_impulse_ns && spec.tolerance_ns >= 1e-4 * spec.max_impulse_ns))
    fail(source, prefix + ".tolerance_ns",
         "expected a tolerance in [1e-4 max, max] = [" + jsonNumber(1e-4 * spec.max_impulse_ns) + ", " +
             jsonNumber(spec.max_impulse_ns) + "] N·s, got " + jsonNumber(spec.tolerance_ns));
}

std::vector<unsigned> noiseSeeds(const PushLimitSpec& spec) {
  std::vector<unsigned> seeds;
  for (const std::string& s : spec.noise_seeds) {
    unsigned seed = 0;
    parseSeed(s, seed);
    seeds.push_back(seed);
  }
  return seeds;
}

std::string describePushLimitSpec(const PushLimitSpec& spec) {
  return joinWords(spec.directions, ", ") + " x noise seeds " + joinWords(spec.noise_seeds, ", ") + ", impulse in [0, " +
         jsonNumber(spec.max_impulse_ns) + "] N·s to " + jsonNumber(spec.tolerance_ns) + " N·s";
}

void checkPushLimitProbes(const std::string& experiment_path, const std::vector<std::string>& overrides,
                          const PushLimitSpec& spec) {
  for (const std::string& d : spec.directions)
    for (const unsigned seed : noiseSeeds(spec)) {
      std::vector<std::string> args = overrides;
      args.push_back(std::string(kImpulseKey) + "=" + jsonNumber(spec.max_impulse_ns));
      args.push_back(std::string(kDirectionKey) + "=" + d);
      args.push_back(std::string(kSeedKey) + "=" + std::to_string(seed));
      loadExperiment(experiment_path, args);
    }
}

double smallestLimit(const std::vector<PushLimitResult>& results) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const PushLimitResult& r : results) smallest = std::min(smallest, r.survived_ns);
  return results.empty() ? std::numeric_limits<double>::quiet_NaN() : smallest;
}

int findPushLimits(const PushLimitSetup& setup, ResultsDatabase& db, int64_t experiment, std::vector<PushLimitResult>& out,
                   PushLimitCounts& counts) {
  out.clear();
  counts = PushLimitCounts{};
  const PushLimitSpec& spec = setup.spec;
  const std::vector<unsigned> seeds = noiseSeeds(spec);
  const auto fellOf = [&](const PlannedRun& run, int64_t& run_id) {
    DoneRunMetric stored;
    if (!doneRunMetric(db, experiment, run.config_hash, "fell", stored)) return -1;
    run_id = stored.run_id;
    counts.falls += stored.fell == 1.0 ? 1 : 0;
    return stored.fell == 1.0 ? 1 : 0;
  };
  const auto runBatch = [&](const Batch& batch) {
    SweepSummary summary;
    counts.runs += static_cast<int>(batch.plan.runs.size());
    return runPlannedSweep(setup.sweep, batch.plan, db, experiment, summary);
  };

  // The unpushed run of each seed: a bisection starts only where it stands.
  Batch unpushed;
  unpushed.plan.name = setup.base.name;
  unpushed.plan.mode = "push-limit";
  for (const unsigned seed : seeds) unpushed.add(setup, {std::string(kImpulseKey) + "=0", std::string(kSeedKey) + "=" + std::to_string(seed)});
  // Validate every probe's config before the first run: the largest impulse of each direction.
  for (const std::string& d : spec.directions) {
    Batch probe;
    probe.add(setup, {std::string(kImpulseKey) + "=" + jsonNumber(spec.max_impulse_ns), std::string(kDirectionKey) + "=" + d,
                      std::string(kSeedKey) + "=" + std::to_string(seeds.front())});
  }
  if (int code = runBatch(unpushed); code != kExitDone) return code;
  std::vector<Bisection> bisections;
  for (const std::string& d : spec.directions)
    for (size_t s = 0; s < seeds.size(); ++s) {
      Bisection b{d, seeds[s], ImpulseBisection(spec.max_impulse_ns, spec.tolerance_ns)};
      int64_t run_id = 0;
      const int fell = fellOf(unpushed.plan.runs[s], run_id);
      if (fell < 0) return kExitSomeRunsFailed;
      b.unpushed_fell = fell == 1;
      if (b.unpushed_fell) b.fell_run = run_id;
      bisections.push_back(std::move(b));
    }

  // Rounds: the next probe of every bisection still open, run as one batch.
  for (;;) {
    Batch round;
    round.plan.name = setup.base.name;
    round.plan.mode = "push-limit";
    std::vector<Bisection*> open;
    for (Bisection& b : bisections)
      if (!b.unpushed_fell && !b.search.done()) {
        round.add(setup, {std::string(kImpulseKey) + "=" + jsonNumber(b.search.next()), std::string(kDirectionKey) + "=" + b.direction,
                          std::string(kSeedKey) + "=" + std::to_string(b.seed)});
        open.push_back(&b);
      }
    if (open.empty()) break;
    if (int code = runBatch(round); code != kExitDone) return code;
    for (size_t i = 0; i < open.size(); ++i) {
      int64_t run_id = 0;
      const int fell = fellOf(round.plan.runs[i], run_id);
      if (fell < 0) return kExitSomeRunsFailed;
      (fell ? open[i]->fell_run : open[i]->survived_run) = run_id;
      open[i]->search.record(fell == 0);
    }
  }

  // The limits, into push_limits.
  PushLimitStore store(db);
  const PlannedRun& point = unpushed.plan.runs.front();
  PushLimitRow row;
  row.experiment = setup.base.name;
  row.point_hash = ResultsDatabase::runHash(describePushLimitSpec(spec) + "\n" + storedConfigJson(point), *point.model_hashes);
  row.overrides = joinWords(setup.fixed_overrides);
  row.params_json = storedConfigJson(point);
  const YAML::Node config = YAML::Load(point.config_json);
  row.push_tread = config["simulation.plant.push_tread"].as<int>();
  row.push_phase = config["simulation.plant.push_phase"].as<double>();
  row.push_duration_s = config["simulation.plant.push_duration_s"].as<double>();
  row.max_impulse_ns = spec.max_impulse_ns;
  row.tolerance_ns = spec.tolerance_ns;
  for (const Bisection& b : bisections) {
    PushLimitResult r{row, b.unpushed_fell};
    r.direction = b.direction;
    r.noise_seed = b.seed;
    r.survived_ns = b.unpushed_fell ? 0.0 : b.search.survivedNs();
    r.fell_ns = b.unpushed_fell ? 0.0 : b.search.fellNs();
    r.probes = b.search.probes();
    r.survived_run_id = b.survived_run;
    r.fell_run_id = b.fell_run;
    store.record(r);
    out.push_back(std::move(r));
  }
  return kExitDone;
}

}  // namespace stairlab
