// The inputs the fuzzers of fuzz/ found crashing or breaking a reader's contract (docs/fuzzing.md),
// kept in fuzz/regressions/<target>/: each reader now gives a result or its documented error, one
// line naming the input. The named tests below say what each fixed input was.
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/experiment/ResolvedConfig.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/replay/TraceTable.h"
#include "runner/sweep/SweepSpec.h"
#include "stabilizer/RobotModel.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

const fs::path kRegressions = fs::path(STAIRLAB_SOURCE_DIR) / "fuzz" / "regressions";

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string scratchFile(const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::path(testing::TempDir()) / "stairlab_fuzz_regressions";
  fs::create_directories(dir);
  const fs::path path = dir / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  return path.string();
}

// The message of the `Error` that `f` throws: "" when it returns; a test failure (and the message)
// when it throws anything else.
template <class Error>
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "undocumented exception: " << e.what();
    return e.what();
  }
  return "";
}

// One line that names `source`, or no error at all.
void expectOneLineNaming(const std::string& message, const std::string& source, const fs::path& input) {
  if (message.empty()) return;
  EXPECT_EQ(message.find('\n'), std::string::npos) << input << ": " << message;
  EXPECT_NE(message.find(source), std::string::npos) << input << ": " << message;
}

// Calls f(path, bytes) for every regression input of `target`; the number of inputs.
int forEachInput(const std::string& target, const std::function<void(const fs::path&, const std::string&)>& f) {
  int n = 0;
  if (!fs::is_directory(kRegressions / target)) return 0;
  for (const auto& entry : fs::directory_iterator(kRegressions / target)) {
    f(entry.path(), readBytes(entry.path()));
    ++n;
  }
  return n;
}

TEST(FuzzRegressions, ExperimentFilesGiveOneLineErrors) {
  forEachInput("fuzz_experiment_yaml", [](const fs::path& input, const std::string& bytes) {
    const std::string path = scratchFile("experiment.yaml", bytes);
    expectOneLineNaming(errorOf<YamlConfigError>([&] { loadExperiment(path); }), path, input);
  });
}

TEST(FuzzRegressions, SweepsGiveOneLineErrors) {
  forEachInput("fuzz_sweep_spec", [](const fs::path& input, const std::string& bytes) {
    const size_t split = bytes.find("\n--\n");
    std::vector<std::string> words;
    if (split != std::string::npos)
      for (size_t start = split + 4; start < bytes.size();) {
        const size_t end = std::min(bytes.find('\n', start), bytes.size());
        if (end > start) words.push_back(bytes.substr(start, end - start));
        start = end + 1;
      }
    const std::string path = scratchFile("sweep.yaml", split == std::string::npos ? bytes : bytes.substr(0, split + 1));
    const std::string message = errorOf<YamlConfigError>([&] { expandSweep(loadExperiment(path), words, path); });
    if (!message.empty()) EXPECT_EQ(message.find('\n'), std::string::npos) << input << ": " << message;
  });
}

TEST(FuzzRegressions, UrdfsGiveOneLineErrors) {
  forEachInput("fuzz_urdf", [](const fs::path& input, const std::string& bytes) {
    expectOneLineNaming(errorOf<std::runtime_error>([&] { parseRobotModel(bytes, "fuzz.urdf"); }), "fuzz.urdf", input);
  });
}

TEST(FuzzRegressions, ResolvedConfigsGiveOneLineErrors) {
  forEachInput("fuzz_resolved_config", [](const fs::path& input, const std::string& bytes) {
    expectOneLineNaming(errorOf<YamlConfigError>([&] { loadResolvedConfig(bytes, "fuzz.json"); }), "fuzz.json", input);
  });
}

TEST(FuzzRegressions, TracesGiveOneLineErrors) {
  forEachInput("fuzz_trace_table", [](const fs::path& input, const std::string& bytes) {
    const std::string path = scratchFile("trace.csv", bytes);
    expectOneLineNaming(errorOf<std::runtime_error>([&] { readTraceTable(path); }), path, input);
  });
}

// fuzz_experiment_yaml: a map key that is a list or a map (`? [a]: 1`) reached yaml-cpp's
// as<std::string>() and left as "yaml-cpp: error at line 1, column 3: bad conversion", naming no file.
TEST(FuzzRegressions, AKeyThatIsAListNamesTheFileAndTheSection) {
  const std::string path = scratchFile("list-key.yaml", readBytes(kRegressions / "fuzz_experiment_yaml" / "list-as-key.yaml"));
  const std::string message = errorOf<YamlConfigError>([&] { loadExperiment(path); });
  EXPECT_EQ(message, path + ": line 1: a key under 'gait' that is a list (expected a name)");
  const std::string top = scratchFile("map-key.yaml", "{? {a: 1}: 2}\n");
  EXPECT_EQ(errorOf<YamlConfigError>([&] { loadExperiment(top); }), top + ": line 1: a key that is a map (expected a name)");
}

// fuzz_resolved_config: a map or a list where the document has a string or a number reached
// as<std::string>() ("bad conversion", no file named).
TEST(FuzzRegressions, AResolvedConfigWithAMapForAValueNamesTheValue) {
  EXPECT_EQ(errorOf<YamlConfigError>([&] {
              loadResolvedConfig(readBytes(kRegressions / "fuzz_resolved_config" / "map-as-leaf.json"), "run.json");
            }),
            "run.json: not a resolved config: config_json's 'stabilizer.dcm.kp' must be a string or a number, got a map");
  EXPECT_EQ(errorOf<YamlConfigError>([&] {
              loadResolvedConfig(readBytes(kRegressions / "fuzz_resolved_config" / "list-as-version.json"), "run.json");
            }),
            "run.json: not a resolved config: 'stairlab_resolved_config' must be a string or a number, got a list");
}

TEST(FuzzRegressions, EveryTargetHasItsInputsHere) {
  EXPECT_GE(forEachInput("fuzz_experiment_yaml", [](const fs::path&, const std::string&) {}), 2);
  EXPECT_GE(forEachInput("fuzz_resolved_config", [](const fs::path&, const std::string&) {}), 2);
}

}  // namespace
}  // namespace stairlab
