// libFuzzer target: an experiment file (runner/experiment/ExperimentConfig.h, loadExperiment) read
// from arbitrary bytes. Contract: a config, or YamlConfigError with a message; then the config
// prints back (resolvedConfigJson, flattenedParameters) without error.
#include <cstddef>
#include <cstdint>

#include "fuzz/FuzzSupport.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/YamlConfig.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace stairlab;
  const std::string path = fuzz::writeScratchFile("experiment.yaml", fuzz::bytesOf(data, size));
  ExperimentConfig config;
  if (!fuzz::expectOnly<YamlConfigError>([&] { config = loadExperiment(path); })) return 0;
  fuzz::expectOnly<fuzz::NeverThrown>([&] {
    (void)resolvedConfigJson(config);
    (void)flattenedParameters(config);
  });
  return 0;
}
