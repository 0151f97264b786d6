// libFuzzer target: the resolved-config reader (runner/experiment/ResolvedConfig.h,
// loadResolvedConfig) that `stairlab run --resolved` feeds a sweep's child. Contract: a config,
// or YamlConfigError with a message; a config read back prints to the document it came from.
// Seeds: with STAIRLAB_FUZZ_WRITE_SEEDS=DIR set, the target writes the resolved config of every
// experiments/*.yaml into DIR and exits (fuzz/run.sh does so before fuzzing).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>

#include "fuzz/FuzzSupport.h"
#include "runner/experiment/ResolvedConfig.h"
#include "runner/experiment/YamlConfig.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  using namespace stairlab;
  const char* dir = std::getenv("STAIRLAB_FUZZ_WRITE_SEEDS");
  if (!dir || !*dir) return 0;
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  for (const auto& entry : fs::directory_iterator(fs::path(STAIRLAB_SOURCE_DIR) / "experiments")) {
    if (entry.path().extension() != ".yaml") continue;
    const ExperimentConfig config = loadExperiment(entry.path().string());
    std::ofstream(fs::path(dir) / (entry.path().stem().string() + ".json")) << resolvedConfigDocument(config, modelFileHashes(config));
  }
  std::exit(0);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace stairlab;
  ExperimentConfig config;
  if (!fuzz::expectOnly<YamlConfigError>([&] { config = loadResolvedConfig(fuzz::bytesOf(data, size), "fuzz.json"); }))
    return 0;
  fuzz::expectOnly<fuzz::NeverThrown>([&] {
    const ExperimentConfig again = loadResolvedConfig(resolvedConfigDocument(config, modelFileHashes(config)), "again");
    if (resolvedConfigJson(again) != resolvedConfigJson(config))
      fuzz::contractBroken("a resolved config does not read back", resolvedConfigJson(config));
  });
  return 0;
}
