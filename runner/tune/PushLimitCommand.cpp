#include "runner/tune/PushLimitCommand.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "runner/common/ExitCode.h"
#include "runner/common/Json.h"
#include "runner/experiment/ResolvedConfig.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/store/ResultsDatabase.h"
#include "runner/tune/PushLimit.h"

namespace stairlab {
namespace {

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    items.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return items;
}

std::string limitText(const PushLimitResult& r, double max_ns) {
  if (r.unpushed_fell) return "fell unpushed";
  if (!std::isfinite(r.fell_ns)) return ">= " + jsonNumber(max_ns);
  return jsonNumber(r.survived_ns);
}

int pushLimit(const PushLimitOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (options.db_path.empty()) throw std::invalid_argument("command line: --db: expected a results database path");
  if (options.jobs < 0) throw std::invalid_argument("command line: --jobs: expected a count >= 0");
  checkRunTimeout(options.run_timeout_s);
  checkPushLimitOverrides(options.overrides);
  PushLimitSpec spec;
  spec.directions = splitList(options.directions);
  spec.noise_seeds = splitList(options.seeds);
  spec.max_impulse_ns = options.max_impulse_ns;
  spec.tolerance_ns = options.tolerance_ns;
  try {
    checkPushLimitSpec(spec, "command line", "push-limit");
  } catch (const YamlConfigError& e) {  // name the option, not a section key
    std::string what = e.what();
    const std::vector<std::pair<std::string, std::string>> options_of_keys = {{"push-limit.directions", "--directions"},
                                                                              {"push-limit.noise_seeds", "--seeds"},
                                                                              {"push-limit.max_impulse_ns", "--max-impulse"},
                                                                              {"push-limit.tolerance_ns", "--tolerance"}};
    for (const auto& [key, option] : options_of_keys)
      if (const size_t at = what.find("key '" + key + "'"); at != std::string::npos)
        what.replace(at, key.size() + 6, "option '" + option + "'");
    throw std::invalid_argument(what);
  }
  // Everything is validated before the database is opened.
  const ExperimentConfig configured = loadExperiment(options.experiment_path, options.overrides);
  checkPushLimitProbes(options.experiment_path, options.overrides, spec);
  const PushLimitSetup setup{experimentRuns(options.experiment_path, options.overrides, options.jobs, options.executable,
                                            options.run_timeout_s, options.db_path),
                             std::move(spec)};
  const std::string executable = sweepExecutable(setup.sweep);

  int64_t experiment = 0;
  ResultsDatabase db = openRunsDatabase(setup, configured.name, executable, experiment);
  const StairPush& push = configured.simulation.plant.stair_push;
  std::printf("push-limit %s: %s; push at phase %s of the first single support on tread %d, %s s on %s\n",
              configured.name.c_str(), describePushLimitSpec(setup.spec).c_str(), jsonNumber(push.phase).c_str(), push.tread,
              jsonNumber(push.duration_s).c_str(), push.link.c_str());
  std::fflush(stdout);
  std::vector<PushLimitResult> results;
  PushLimitCounts counts;
  if (int code = findPushLimits(setup, db, experiment, results, counts); code != kExitDone) {
    std::fprintf(stderr, "push-limit: %s\n", code == kExitInterrupted ? "interrupted: rerun the same command to resume"
                                                                       : "stopped: runs failed");
    return code;
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\nlargest impulse survived [N·s] (to %s N·s; smallest fallen in brackets)\n%-10s",
              jsonNumber(setup.spec.tolerance_ns).c_str(), "direction");
  for (const std::string& s : setup.spec.noise_seeds) std::printf(" %18s", ("noise seed " + s).c_str());
  std::printf(" %10s\n", "smallest");
  const size_t seeds = setup.spec.noise_seeds.size();
  for (size_t d = 0; d < setup.spec.directions.size(); ++d) {
    std::printf("%-10s", setup.spec.directions[d].c_str());
    std::vector<PushLimitResult> row(results.begin() + d * seeds, results.begin() + (d + 1) * seeds);
    for (const PushLimitResult& r : row) {
      const std::string fell = r.unpushed_fell || !std::isfinite(r.fell_ns) ? "" : " (" + jsonNumber(r.fell_ns) + ")";
      std::printf(" %18s", (limitText(r, setup.spec.max_impulse_ns) + fell).c_str());
    }
    std::printf(" %10s\n", jsonNumber(smallestLimit(row)).c_str());
  }
  std::printf("smallest over all: %s N·s; %d runs, %d fell (%.1f s wall); table push_limits of %s\n",
              jsonNumber(smallestLimit(results)).c_str(), counts.runs, counts.falls, wall_s, options.db_path.c_str());
  return kExitDone;
}

}  // namespace

void checkPushLimitOverrides(const std::vector<std::string>& overrides) {
  for (const std::string& word : overrides) {
    const size_t eq = word.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("command line: '" + word + "': expected key=value");
    const std::string key = word.substr(0, eq), value = word.substr(eq + 1);
    if (value.find(',') != std::string::npos || value.find('(') != std::string::npos || value.rfind('[', 0) == 0)
      throw std::invalid_argument("command line: key '" + key + "': expected one value (push-limit runs no sweep), got '" + value + "'");
    if (key.rfind("sweep.", 0) == 0)
      throw std::invalid_argument("command line: key '" + key + "': expected an experiment key (push-limit runs no sweep)");
    for (const char* own : {"simulation.plant.push_impulse_ns", "simulation.plant.push_direction", "simulation.noise_seed"})
      if (key == own)
        throw std::invalid_argument("command line: key '" + key + "': expected a key the bisection does not set (directions: "
                                    "--directions, seeds: --seeds)");
  }
}

int runPushLimitCommand(const PushLimitOptions& options) {
  try {
    return pushLimit(options);
  } catch (const ResultsDatabaseError& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "stairlab: %s%s\n", e.storageFailed() ? "storage failed: " : "", e.what());
    return e.storageFailed() ? kExitStorageFailed : kExitBadInput;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace stairlab
