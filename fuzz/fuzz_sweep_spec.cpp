// libFuzzer target: the sweep grammar (runner/sweep/SweepSpec.h, expandSweep): an experiment file
// whose `sweep:` section holds the axes, then, after a line "--", command-line words one per line
// (key=value, key=a,b, key=range(a, b, step), a+b=values, sweep.mode=...). Contract: a spec, or
// YamlConfigError with a message; the first points' configs are what loadExperiment makes of
// their overrides (as SweepSpec.h promises). Expansion stops (as a pass) after kMaxRuns runs:
// large sweeps are legal and would only slow the fuzzer.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz/FuzzSupport.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/sweep/SweepSpec.h"

namespace {
constexpr int kMaxRuns = 2000;
constexpr size_t kCheckedPoints = 3;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace stairlab;
  const std::string text = fuzz::bytesOf(data, size);
  const size_t split = text.find("\n--\n");
  std::vector<std::string> words;
  if (split != std::string::npos)
    for (size_t start = split + 4; start < text.size();) {
      const size_t end = std::min(text.find('\n', start), text.size());
      if (end > start) words.push_back(text.substr(start, end - start));
      start = end + 1;
    }
  const std::string path =
      fuzz::writeScratchFile("sweep.yaml", split == std::string::npos ? text : text.substr(0, split + 1));
  ExperimentConfig base;
  if (!fuzz::expectOnly<YamlConfigError>([&] { base = loadExperiment(path); })) return 0;
  int runs = 0;
  std::vector<std::string> planned;  // resolvedConfigJson of the first points
  SweepSpec spec;
  try {
    if (!fuzz::expectOnly<YamlConfigError>([&] {
          spec = expandSweep(base, words, path, [&](const SweepPoint& point, const ExperimentConfig& config) {
            (void)describePoint(point);
            if (planned.size() < kCheckedPoints) planned.push_back(resolvedConfigJson(config));
            if (++runs >= kMaxRuns) throw fuzz::Enough{};
          });
        }))
      return 0;
  } catch (const fuzz::Enough&) {
    return 0;
  }
  for (size_t i = 0; i < planned.size() && i < spec.points.size(); ++i) {
    ExperimentConfig loaded;
    try {
      loaded = loadExperiment(path, runOverrides(spec, spec.points[i]));
    } catch (const std::exception& e) {
      fuzz::contractBroken("a planned point does not load", e.what());
    }
    if (resolvedConfigJson(loaded) != planned[i])
      fuzz::contractBroken("a planned point loads to another config", describePoint(spec.points[i]));
  }
  return 0;
}
