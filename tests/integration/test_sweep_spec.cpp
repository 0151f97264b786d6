// Sweep expansion (runner/sweep/SweepSpec.h): value syntaxes, the four modes, replicates, command-line
// axes and fixed overrides, and the one-line error of every bad input, asserted by text.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "runner/experiment/ExperimentConfig.h"
#include "runner/common/Json.h"
#include "runner/config/ConvergedPhysicsRate.h"
#include "runner/sweep/SweepSpec.h"
#include "runner/experiment/YamlConfig.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

const std::string kFig4 = std::string(STAIRLAB_SOURCE_DIR) + "/experiments/paper-fig4-com-admittance.yaml";
const std::string kKp = "stabilizer.dcm.kp";
const std::string kKi = "stabilizer.dcm.ki";
const std::string kHeight = "scene.step_height_m";

// A minimal experiment (one step, paper defaults) with `sweep` appended: a new file per call, in a
// fresh directory per test.
std::string writeExperiment(const std::string& sweep) {
  static std::string current_test;
  static int count = 0;
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(testing::TempDir()) / "stairlab_sweep_spec" / info->name();
  if (current_test != info->name()) {
    current_test = info->name();
    count = 0;
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  const std::string path = (dir / ("sweep-test-" + std::to_string(count++) + ".yaml")).string();
  std::ofstream(path) << "name: sweep-test\nscene: {num_steps: 1, step_height_m: 0.185}\n" << sweep;
  return path;
}

SweepSpec expand(const std::string& path, const std::vector<std::string>& words = {}) {
  return expandSweep(loadExperiment(path), words, path);
}

// The message of the YamlConfigError that expansion throws ("" if none).
std::string expandError(const std::string& path, const std::vector<std::string>& words = {}) {
  try {
    expand(path, words);
  } catch (const YamlConfigError& e) {
    return e.what();
  }
  return "";
}

// The values of `key` over the points, as written in their overrides.
std::vector<std::string> valuesOf(const SweepSpec& spec, const std::string& key) {
  std::vector<std::string> values;
  for (const auto& p : spec.points)
    for (const auto& o : p.overrides)
      if (o.rfind(key + "=", 0) == 0) values.push_back(o.substr(key.size() + 1));
  return values;
}

std::vector<double> numbersOf(const SweepSpec& spec, const std::string& key) {
  std::vector<double> numbers;
  for (const auto& v : valuesOf(spec, key)) numbers.push_back(std::stod(v));
  return numbers;
}

using Texts = std::vector<std::string>;

TEST(SweepSpec, CommandLineListIsAnAxisWithCanonicalNumbers) {
  const SweepSpec spec = expand(writeExperiment(""), {kKp + "=1,3.0,0.50,1e1"});
  EXPECT_EQ(spec.mode, "grid");
  EXPECT_EQ(valuesOf(spec, kKp), (Texts{"1", "3", "0.5", "10"}));
  ASSERT_EQ(spec.points.size(), 4u);
  EXPECT_EQ(spec.points[2].overrides, (Texts{kKp + "=0.5"}));
  EXPECT_TRUE(spec.fixed_overrides.empty());
}

TEST(SweepSpec, YamlListAndBracketListGiveTheSameText) {
  const SweepSpec from_file = expand(writeExperiment("sweep:\n  parameters:\n    " + kKp + ": [1, 3.0, 0.50]\n"));
  const SweepSpec from_words = expand(writeExperiment(""), {kKp + "=[1, 3, 0.5]"});
  EXPECT_EQ(valuesOf(from_file, kKp), (Texts{"1", "3", "0.5"}));
  EXPECT_EQ(valuesOf(from_words, kKp), valuesOf(from_file, kKp));
}

TEST(SweepSpec, ScalarSectionValueParsesLikeTheCommandLine) {
  const SweepSpec spec = expand(writeExperiment("sweep:\n  parameters:\n    " + kKp + ": \"2, 4\"\n    " + kKi +
                                                ": \"linspace(0, 10, 3)\"\n"));
  EXPECT_EQ(valuesOf(spec, kKp), (Texts{"2", "2", "2", "4", "4", "4"}));
  EXPECT_EQ(valuesOf(spec, kKi), (Texts{"0", "5", "10", "0", "5", "10"}));
}

// Python semantics: stop excluded; values are start + k * step, printed as the decimals one wrote
// (0.1 + 0.05 is 0.15000000000000002 in binary; the sweep must say 0.15).
TEST(SweepSpec, RangeExcludesStopWithoutFloatAccumulation) {
  const std::string path = writeExperiment("");
  EXPECT_EQ(valuesOf(expand(path, {kHeight + "=range(0.10,0.25,0.05)"}), kHeight), (Texts{"0.1", "0.15", "0.2"}));
  EXPECT_EQ(valuesOf(expand(path, {kKp + "=range(1, 4, 1)"}), kKp), (Texts{"1", "2", "3"}));
  EXPECT_EQ(valuesOf(expand(path, {kKp + "=range(5,0,-2)"}), kKp), (Texts{"5", "3", "1"}));
  // Ten tenths: accumulating 0.1 would print 0.30000000000000004, 0.7999999999999999, ... and
  // might add 1.0 as an eleventh value.
  Texts tenths;
  for (int k = 0; k < 10; ++k) tenths.push_back(k == 0 ? "0" : "0." + std::to_string(k));
  EXPECT_EQ(valuesOf(expand(path, {kKi + "=range(0,1,0.1)"}), kKi), tenths);
}

TEST(SweepSpec, LinspaceIncludesBothEnds) {
  const std::string path = writeExperiment("");
  EXPECT_EQ(valuesOf(expand(path, {kKp + "=linspace(0,1,5)"}), kKp), (Texts{"0", "0.25", "0.5", "0.75", "1"}));
  EXPECT_EQ(valuesOf(expand(path, {kKp + "=linspace(2, 3, 1)"}), kKp), (Texts{"2"}));
  const std::vector<double> v = numbersOf(expand(path, {kKi + "=linspace(0.1, 0.7, 7)"}), kKi);
  ASSERT_EQ(v.size(), 7u);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(v[i], std::stod("0." + std::to_string(i + 1))) << i;
}

TEST(SweepSpec, LogspaceSpansPowersOfTen) {
  const SweepSpec spec = expand(writeExperiment(""), {kKp + "=logspace(-2, 1, 4)"});
  EXPECT_EQ(valuesOf(spec, kKp), (Texts{"0.01", "0.1", "1", "10"}));
}

// Grid: the product of the axis lengths, first axis slowest; checked against nested loops.
TEST(SweepSpec, GridIsTheCartesianProductFirstAxisSlowest) {
  const Texts kp{"1", "2"}, ki{"5", "6", "7"}, height{"0.15", "0.185"};
  const SweepSpec spec = expand(writeExperiment("sweep:\n  parameters:\n    " + kKp + ": [1, 2]\n    " + kKi +
                                                ": [5, 6, 7]\n"),
                                {kHeight + "=0.15,0.185"});
  ASSERT_EQ(spec.points.size(), kp.size() * ki.size() * height.size());
  size_t i = 0;
  for (const auto& a : kp)
    for (const auto& b : ki)
      for (const auto& c : height) {
        EXPECT_EQ(spec.points[i].overrides, (Texts{kKp + "=" + a, kKi + "=" + b, kHeight + "=" + c})) << i;
        EXPECT_EQ(spec.points[i].index, static_cast<int>(i));
        ++i;
      }
}

TEST(SweepSpec, ZipPairsTheShippedFig4Runs) {
  const SweepSpec spec = expand(kFig4);
  EXPECT_EQ(spec.mode, "zip");
  ASSERT_EQ(spec.points.size(), 2u);
  EXPECT_EQ(spec.points[0].overrides, (Texts{"stabilizer.admittance.com_x=0", "stabilizer.admittance.com_y=0"}));
  EXPECT_EQ(spec.points[1].overrides, (Texts{"stabilizer.admittance.com_x=20", "stabilizer.admittance.com_y=10"}));
}

TEST(SweepSpec, ZipLengthMismatchNamesBothKeys) {
  const std::string path = writeExperiment("sweep:\n  mode: zip\n  parameters:\n    " + kKp + ": [1, 2]\n    " + kKi +
                                           ": [5, 6, 7]\n");
  EXPECT_EQ(expandError(path), path + ": sweep mode zip: parameters 'stabilizer.dcm.kp' (2 values) and "
                                      "'stabilizer.dcm.ki' (3 values) differ in length (expected lists of equal length)");
  EXPECT_EQ(expandError(kFig4, {"stabilizer.admittance.com_y=0,5,10"}),
            "command line: sweep mode zip: parameters 'stabilizer.admittance.com_x' (2 values) and "
            "'stabilizer.admittance.com_y' (3 values) differ in length (expected lists of equal length)");
}

std::string samplingSection(const std::string& mode, int samples, int seed) {
  return "sweep:\n  mode: " + mode + "\n  samples: " + std::to_string(samples) + "\n  seed: " + std::to_string(seed) +
         "\n  parameters:\n    " + kKp + ": {low: 1, high: 9}\n    " + kKi + ": {low: 0.01, high: 100, log: true}\n";
}

TEST(SweepSpec, RandomIsSeededWithinBoundsAndLogUniform) {
  const int n = 200;
  const SweepSpec a = expand(writeExperiment(samplingSection("random", n, 3)));
  const SweepSpec b = expand(writeExperiment(samplingSection("random", n, 3)));
  const SweepSpec c = expand(writeExperiment(samplingSection("random", n, 4)));
  ASSERT_EQ(a.points.size(), static_cast<size_t>(n));
  EXPECT_EQ(valuesOf(a, kKp), valuesOf(b, kKp));
  EXPECT_EQ(valuesOf(a, kKi), valuesOf(b, kKi));
  EXPECT_NE(valuesOf(a, kKp), valuesOf(c, kKp));
  int ki_below_1 = 0;
  for (const double kp : numbersOf(a, kKp)) EXPECT_TRUE(kp >= 1 && kp <= 9) << kp;
  for (const double ki : numbersOf(a, kKi)) {
    EXPECT_TRUE(ki >= 0.01 && ki <= 100) << ki;
    ki_below_1 += ki < 1;
  }
  // Log-uniform on [1e-2, 1e2]: half the mass lies below 1 (uniform would put 1 % there). With 200
  // samples the binomial standard deviation is 3.5 %: 35 %..65 % is a 4-sigma band.
  EXPECT_GT(ki_below_1, 0.35 * n);
  EXPECT_LT(ki_below_1, 0.65 * n);
}

// The documented mapping, computed independently: one mt19937_64 word per coordinate, top 53 bits.
// std::mt19937_64's output is fixed by the standard, so these numbers are the same everywhere.
TEST(SweepSpec, RandomFollowsTheDocumentedPortableMapping) {
  const SweepSpec spec = expand(writeExperiment("sweep:\n  mode: random\n  samples: 5\n  seed: 11\n  parameters:\n    " +
                                                kKp + ": {low: 1, high: 9}\n    " + kKi + ": [10, 20, 30, 40]\n"));
  std::mt19937_64 rng(11);
  Texts kp, ki;
  const Texts list{"10", "20", "30", "40"};
  for (int i = 0; i < 5; ++i) {
    const double u = static_cast<double>(rng() >> 11) / 9007199254740992.0;  // 2^53
    kp.push_back(jsonNumber(1 + u * 8));
    ki.push_back(list[static_cast<size_t>(static_cast<double>(rng() >> 11) / 9007199254740992.0 * 4)]);
  }
  EXPECT_EQ(valuesOf(spec, kKp), kp);
  EXPECT_EQ(valuesOf(spec, kKi), ki);
}

TEST(SweepSpec, LatinHypercubeHitsEveryStratumOncePerAxis) {
  const int n = 16;
  const std::string section = "sweep:\n  mode: lhs\n  samples: 16\n  seed: SEED\n  parameters:\n    " + kKp +
                              ": {low: 0, high: 1}\n    " + kKi + ": {low: 2, high: 5}\n";
  const auto with_seed = [&](int seed) {
    std::string s = section;
    s.replace(s.find("SEED"), 4, std::to_string(seed));
    return expand(writeExperiment(s));
  };
  const SweepSpec a = with_seed(1), b = with_seed(1), c = with_seed(2);
  ASSERT_EQ(a.points.size(), static_cast<size_t>(n));
  EXPECT_EQ(valuesOf(a, kKp), valuesOf(b, kKp));
  EXPECT_NE(valuesOf(a, kKp), valuesOf(c, kKp));
  for (const auto& [key, low, high] : {std::tuple{kKp, 0.0, 1.0}, std::tuple{kKi, 2.0, 5.0}}) {
    std::vector<int> hits(n, 0);
    for (const double x : numbersOf(a, key)) {
      ASSERT_TRUE(x >= low && x < high) << key << " " << x;
      ++hits[static_cast<size_t>((x - low) / (high - low) * n)];
    }
    EXPECT_EQ(hits, std::vector<int>(n, 1)) << key;
  }
  // Not the identity design (strata in order on both axes): the permutations are shuffled.
  EXPECT_NE(valuesOf(a, kKp), valuesOf(a, kKi));
  const std::vector<double> kp = numbersOf(a, kKp);
  EXPECT_FALSE(std::is_sorted(kp.begin(), kp.end()));
}

TEST(SweepSpec, LatinHypercubeOverAListUsesEveryValueEqually) {
  const SweepSpec spec = expand(writeExperiment("sweep:\n  mode: lhs\n  samples: 6\n  parameters:\n    " + kKp +
                                                ": [1, 2, 3]\n"));
  Texts values = valuesOf(spec, kKp);
  std::sort(values.begin(), values.end());
  EXPECT_EQ(values, (Texts{"1", "1", "2", "2", "3", "3"}));
}

TEST(SweepSpec, ReplicatesRepeatEachPointWithDistinctSeeds) {
  const std::string path = writeExperiment("sweep:\n  replicates: 3\n  parameters:\n    " + kKp + ": [1, 2]\n");
  const SweepSpec spec = expand(path, {"simulation.seed=7"});
  ASSERT_EQ(spec.points.size(), 6u);
  EXPECT_EQ(spec.replicates, 3);
  for (int d = 0; d < 2; ++d) {
    std::set<unsigned> seeds;
    for (int r = 0; r < 3; ++r) {
      const SweepPoint& p = spec.points[3 * d + r];
      EXPECT_EQ(p.replicate, r);
      EXPECT_EQ(p.design, d);
      EXPECT_EQ(p.overrides.front(), kKp + "=" + std::to_string(d + 1));
      EXPECT_EQ(p.overrides.back(), "simulation.seed=" + std::to_string(p.seed));
      // Paired design: replicate r has the same seed at every point.
      EXPECT_EQ(p.seed, spec.points[r].seed);
      seeds.insert(p.seed);
      // The override list loads to exactly that seed.
      EXPECT_EQ(loadExperiment(path, runOverrides(spec, p)).simulation.seed, p.seed);
    }
    EXPECT_EQ(seeds.size(), 3u);
    EXPECT_EQ(spec.points[3 * d].seed, 7u) << "replicate 0 keeps the base seed";
  }
  // Without replicates, no seed override: the base seed in the base config.
  const SweepSpec single = expand(path, {"sweep.replicates=1"});
  ASSERT_EQ(single.points.size(), 2u);
  EXPECT_EQ(single.points[1].overrides, (Texts{kKp + "=2"}));
  EXPECT_EQ(single.points[1].seed, 0u);
}

// No axes, one replicate: one run that resolves to the same config as a plain `stairlab run`.
TEST(SweepSpec, SweepWithoutAxesIsThePlainRun) {
  const std::string path = writeExperiment("");
  const SweepSpec spec = expand(path, {kKp + "=3"});
  ASSERT_EQ(spec.points.size(), 1u);
  EXPECT_TRUE(spec.points[0].overrides.empty());
  EXPECT_EQ(resolvedConfigJson(loadExperiment(path, runOverrides(spec, spec.points[0]))),
            resolvedConfigJson(loadExperiment(path, {kKp + "=3"})));
}

TEST(SweepSpec, CommandLineAxisReplacesTheSectionAxisInPlace) {
  const SweepSpec spec = expand(writeExperiment("sweep:\n  parameters:\n    " + kKp + ": [1, 2]\n    " + kKi +
                                                ": [5]\n"),
                                {kKp + "=7,8,9"});
  ASSERT_EQ(spec.points.size(), 3u);
  EXPECT_EQ(spec.points[0].overrides, (Texts{kKp + "=7", kKi + "=5"}));
  EXPECT_EQ(valuesOf(spec, kKp), (Texts{"7", "8", "9"}));
}

TEST(SweepSpec, FixedOverrideRemovesTheAxis) {
  const SweepSpec spec = expand(kFig4, {"stabilizer.admittance.com_x=5.0"});
  EXPECT_EQ(spec.fixed_overrides, (Texts{"stabilizer.admittance.com_x=5"}));
  ASSERT_EQ(spec.points.size(), 2u);
  EXPECT_EQ(spec.points[0].overrides, (Texts{"stabilizer.admittance.com_y=0"}));
  EXPECT_EQ(spec.points[1].overrides, (Texts{"stabilizer.admittance.com_y=10"}));
  EXPECT_EQ(runOverrides(spec, spec.points[1]),
            (Texts{"stabilizer.admittance.com_x=5", "stabilizer.admittance.com_y=10"}));
}

// Keys joined by '+' are one axis (the paper's A_cop): every key takes the axis's value at each
// point, from the command line or the section, in any mode.
const std::string kCopX = "stabilizer.admittance.cop_x";
const std::string kCopY = "stabilizer.admittance.cop_y";
const std::string kCop = kCopX + "+" + kCopY;

TEST(SweepSpec, TiedKeysAreOneAxisTakingTheSameValue) {
  const std::string path = writeExperiment("");
  const SweepSpec spec = expand(path, {kCop + "=0.005,0.010,0.02", kKp + "=1,2"});
  ASSERT_EQ(spec.points.size(), 6u) << "3 x 2: the tie is one axis";
  EXPECT_EQ(spec.points[0].overrides, (Texts{kCopX + "=0.005", kCopY + "=0.005", kKp + "=1"}));
  EXPECT_EQ(spec.points[5].overrides, (Texts{kCopX + "=0.02", kCopY + "=0.02", kKp + "=2"}));
  EXPECT_EQ(valuesOf(spec, kCopX), valuesOf(spec, kCopY));
  EXPECT_EQ(valuesOf(spec, kCopX), (Texts{"0.005", "0.005", "0.01", "0.01", "0.02", "0.02"}));

  const std::string file = writeExperiment("sweep:\n  parameters:\n    " + kCop + ": [0.005, 0.01, 0.02]\n");
  const SweepSpec section = expand(file);
  ASSERT_EQ(section.points.size(), 3u);
  EXPECT_EQ(section.points[1].overrides, (Texts{kCopX + "=0.01", kCopY + "=0.01"}));
  EXPECT_EQ(expand(file, {kCop + "=range(0.01, 0.03, 0.01)"}).points.size(), 2u) << "a tie word replaces the tie";

  // Fixing one key of a tie leaves the other's axis; a fixed tie word sets both keys.
  const SweepSpec untied = expand(file, {kCopX + "=0.004"});
  EXPECT_EQ(untied.fixed_overrides, (Texts{kCopX + "=0.004"}));
  EXPECT_EQ(valuesOf(untied, kCopY), (Texts{"0.005", "0.01", "0.02"}));
  EXPECT_EQ(expand(file, {kCop + "=0.004"}).fixed_overrides, (Texts{kCopX + "=0.004", kCopY + "=0.004"}));
  EXPECT_EQ(expand(file, {kCop + "=0.004"}).points.size(), 1u);

  // Sampled: one draw per point for both keys.
  const SweepSpec sampled = expand(writeExperiment("sweep:\n  mode: lhs\n  samples: 4\n  parameters:\n    " + kCop +
                                                   ": {low: 0.001, high: 0.02}\n"));
  ASSERT_EQ(sampled.points.size(), 4u);
  EXPECT_EQ(valuesOf(sampled, kCopX), valuesOf(sampled, kCopY));

  // Each point's config is what a run loads with the point's overrides.
  const auto words = std::vector<std::string>{kCop + "=0.005,0.01", kKp + "=3"};
  std::vector<std::pair<SweepPoint, std::string>> visited;
  const SweepSpec two = expandSweep(loadExperiment(path), words, path, [&](const SweepPoint& p, const ExperimentConfig& c) {
    visited.emplace_back(p, resolvedConfigJson(c));
  });
  ASSERT_EQ(visited.size(), 2u);
  for (const auto& [point, json] : visited)
    EXPECT_EQ(json, resolvedConfigJson(loadExperiment(path, runOverrides(two, point)))) << describePoint(point);
}

TEST(SweepSpec, BadTiesAreNamed) {
  const std::string path = writeExperiment("");
  const std::string form = " (expected tied keys as key1+key2, e.g. stabilizer.admittance.cop_x+stabilizer.admittance.cop_y)";
  EXPECT_EQ(expandError(path, {kCopX + "+=1,2"}),
            "command line: sweep parameter '" + kCopX + "+': empty key" + form);
  EXPECT_EQ(expandError(path, {kCopX + "+" + kCopX + "=1,2"}),
            "command line: sweep parameter '" + kCopX + "+" + kCopX + "': key '" + kCopX + "' appears twice" + form);
  EXPECT_EQ(expandError(path, {kCopX + "+stabilizer.admittance.cop_z=0.01"}),
            "command line: unknown sweep parameter 'stabilizer.admittance.cop_z' in '" + kCopX +
                "+stabilizer.admittance.cop_z' (did you mean 'stabilizer.admittance.cop_x'?)");
  EXPECT_EQ(expandError(path, {kCopX + "+robot.locked_joints=[NECK_Y]"}),
            "command line: sweep parameter '" + kCopX + "+robot.locked_joints': key 'robot.locked_joints' takes a list "
            "of names and cannot be tied (expected number or text keys)");
  EXPECT_EQ(expandError(path, {kCopX + "+gait.stair_mode=0.01,0.02"}),
            "command line: sweep parameter '" + kCopX + "+gait.stair_mode': keys '" + kCopX + "' and 'gait.stair_mode' "
            "take different kinds of values (numbers and text): expected tied keys of one kind");
  EXPECT_EQ(expandError(path, {kCop + "=0.01,-1"}),
            "command line: sweep value '" + kCop + "=-1': key '" + kCopX + "': expected a number in [0, 1] rad/(N·m·s), got -1");
  const std::string file = writeExperiment("sweep:\n  parameters:\n    " + kCopX + "++" + kCopY + ": [0.01]\n");
  EXPECT_EQ(expandError(file), file + ": sweep parameter '" + kCopX + "++" + kCopY + "': empty key" + form);
}

TEST(SweepSpec, CommandLineSetsSectionOptions) {
  const SweepSpec spec = expand(kFig4, {"sweep.mode=grid", "sweep.replicates=2"});
  EXPECT_EQ(spec.mode, "grid");
  EXPECT_EQ(spec.points.size(), 8u);  // 2 x 2 grid, two replicates each
}

TEST(SweepSpec, DescribePointIsOneLine) {
  const SweepSpec spec = expand(writeExperiment("sweep:\n  replicates: 2\n"), {kKp + "=1,2", kHeight + "=0.15"});
  EXPECT_EQ(describePoint(spec.points[0]), "#0 stabilizer.dcm.kp=1 (seed 0)");
  EXPECT_EQ(describePoint(spec.points[3]),
            "#3 stabilizer.dcm.kp=2 (replicate 1, seed " + std::to_string(spec.points[3].seed) + ")");
  EXPECT_EQ(describePoint(expand(writeExperiment("")).points[0]), "#0 (no overrides) (seed 0)");
}

// Every bad input: one line naming the source, the key and the expected form.
TEST(SweepSpec, UnknownParameterIsNamed) {
  const std::string path = writeExperiment("sweep:\n  parameters:\n    stabilizer.dcm.kpp: [1, 2]\n");
  EXPECT_EQ(expandError(path), path + ": unknown sweep parameter 'stabilizer.dcm.kpp' (did you mean 'stabilizer.dcm.kp'?)");
  EXPECT_EQ(expandError(writeExperiment(""), {"dcm.kp=1,2"}),
            "command line: unknown sweep parameter 'dcm.kp' (did you mean 'stabilizer.dcm.kp'?)");
  EXPECT_EQ(expandError(writeExperiment(""), {"sweep.sample=3"}),
            "command line: unknown key 'sweep.sample' (expected one of: mode, parameters, replicates, samples, seed)");
}

// The section's fixed keys are SweepSection's field list: types and domains as for every experiment
// key, from the file or from a sweep.* word.
TEST(SweepSpec, SectionKeysAreCheckedByTheirFieldList) {
  const std::string typed = writeExperiment("sweep:\n  samples: many\n");
  EXPECT_EQ(expandError(typed), typed + ": key 'sweep.samples': expected an integer, got 'many'");
  const std::string listed = writeExperiment("sweep:\n  mode: [grid]\n");
  EXPECT_EQ(expandError(listed), listed + ": key 'sweep.mode': expected a string, got a list");
  const std::string parameters = writeExperiment("sweep:\n  parameters: [1, 2]\n");
  EXPECT_EQ(expandError(parameters), parameters + ": key 'sweep.parameters': expected a map, got a list");
  EXPECT_EQ(expandError(writeExperiment(""), {"sweep.replicates=1.5"}),
            "command line: key 'sweep.replicates': expected an integer, got '1.5'");
  EXPECT_EQ(expandError(writeExperiment(""), {"sweep.samples=2000000"}),
            "command line: key 'sweep.samples': expected an integer in [0, 1e+06], got 2000000");
  EXPECT_EQ(expandError(writeExperiment(""), {"sweep.seed=-1"}),
            "command line: key 'sweep.seed': expected a non-negative integer, got '-1'");
  EXPECT_EQ(expandError(writeExperiment(""), {"sweep.parameters={a: 1}"}),
            "command line: key 'sweep.parameters': expected axes as words key=values (stabilizer.dcm.kp=1,3,5)");
  const SweepSpec seeded = expand(writeExperiment("sweep:\n  mode: random\n  samples: 2\n  parameters:\n    " + kKp +
                                                  ": {low: 1, high: 2}\n"),
                                  {"sweep.seed=18446744073709551615"});
  EXPECT_EQ(seeded.points.size(), 2u);
}

TEST(SweepSpec, MalformedCallsAreRejected) {
  const std::string path = writeExperiment("");
  const std::string where = "command line: sweep parameter 'stabilizer.dcm.kp': ";
  EXPECT_EQ(expandError(path, {kKp + "=range(1,2)"}),
            where + "malformed 'range(1,2)': expected range(start, stop, step) with three numbers");
  EXPECT_EQ(expandError(path, {kKp + "=range(1,x,1)"}),
            where + "malformed 'range(1,x,1)': expected range(start, stop, step) with three numbers");
  EXPECT_EQ(expandError(path, {kKp + "=range(1,2,0)"}), where + "'range(1,2,0)': expected a non-zero step");
  EXPECT_EQ(expandError(path, {kKp + "=range(1,2,-1)"}),
            where + "'range(1,2,-1)' is empty: expected a step whose sign goes from start toward stop (stop is excluded)");
  EXPECT_EQ(expandError(path, {kKp + "=range(1,1,1)"}),
            where + "'range(1,1,1)' is empty: expected a step whose sign goes from start toward stop (stop is excluded)");
  EXPECT_EQ(expandError(path, {kKp + "=linspace(0,1,0)"}), where + "'linspace(0,1,0)': expected an integer n in [1, 100000], got 0");
  EXPECT_EQ(expandError(path, {kKp + "=linspace(0,1)"}),
            where + "malformed 'linspace(0,1)': expected linspace(start, stop, n) with two numbers and an integer n >= 1");
  EXPECT_EQ(expandError(path, {kKp + "=logspace(0,1,2.5)"}),
            where + "malformed 'logspace(0,1,2.5)': expected logspace(start, stop, n) with two numbers and an integer n >= 1");
  EXPECT_EQ(expandError(path, {kKp + "=range(1,2,1"}),
            where + "malformed 'range(1,2,1': expected range(start, stop, step) with three numbers");
  const std::string file = writeExperiment("sweep:\n  parameters:\n    " + kKp + ": \"range(0, 1, 0)\"\n");
  EXPECT_EQ(expandError(file), file + ": sweep parameter 'stabilizer.dcm.kp': 'range(0, 1, 0)': expected a non-zero step");
}

TEST(SweepSpec, NonNumericAndNanValuesReachTheTypeCheck) {
  const std::string path = writeExperiment("");
  EXPECT_EQ(expandError(path, {kKp + "=1,abc"}),
            "command line: sweep value 'stabilizer.dcm.kp=abc': key 'stabilizer.dcm.kp': expected a finite number, got 'abc'");
  EXPECT_EQ(expandError(path, {kKp + "=1,.nan"}),
            "command line: sweep value 'stabilizer.dcm.kp=.nan': key 'stabilizer.dcm.kp': expected a finite number, got '.nan'");
  EXPECT_EQ(expandError(path, {kKp + "=1,nan"}),
            "command line: sweep value 'stabilizer.dcm.kp=nan': key 'stabilizer.dcm.kp': expected a finite number, got 'nan'");
  const std::string file = writeExperiment("sweep:\n  parameters:\n    scene.num_steps: [1, 1.5]\n");
  EXPECT_EQ(expandError(file),
            file + ": sweep value 'scene.num_steps=1.5': key 'scene.num_steps': expected an integer, got '1.5'");
  EXPECT_EQ(expandError(path, {kKp + "=1,,2"}),
            "command line: sweep parameter 'stabilizer.dcm.kp': empty value in '1,,2': expected values separated by commas");
}

TEST(SweepSpec, OutOfDomainValuesSurfaceWithTheirPoint) {
  const std::string path = writeExperiment("");
  EXPECT_EQ(expandError(path, {"scene.num_steps=1,-1"}),
            "command line: sweep value 'scene.num_steps=-1': key 'scene.num_steps': expected an integer in [0, 100], got -1");
  const std::string file = writeExperiment("sweep:\n  parameters:\n    " + kKp + ": [5, -5]\n");
  EXPECT_EQ(expandError(file), file + ": sweep value 'stabilizer.dcm.kp=-5': key 'stabilizer.dcm.kp': expected a number "
                                      "in [0, 500] 1/s, got -5");
  // A fixed override is the loader's own message.
  EXPECT_EQ(expandError(path, {kKp + "=-5"}),
            "command line: key 'stabilizer.dcm.kp': expected a number in [0, 500] 1/s, got -5");
  // Each value is fine alone, the pair is not: the point is named.
  EXPECT_EQ(expandError(path, {"gait.single_support_s=0.6,1.4", "gait.takeoff_duration_s=0.42,0.55"}),
            "command line: sweep point 1 (gait.single_support_s=0.6, gait.takeoff_duration_s=0.55): key "
            "'gait.takeoff_duration_s': expected takeoff_duration_s + landing_duration_s < single_support_s (0.6 s), got "
            "0.55 + 0.1");
  // The rise a swing must clear, per point: rise and apex are both axes (a tie names the apex).
  EXPECT_EQ(expandError(path, {"scene.step_height_m=0.1,0.2", "gait.swing_height_m=0.35,0.19"}),
            "command line: sweep point 3 (scene.step_height_m=0.2, gait.swing_height_m=0.19): key "
            "'gait.swing_height_m': expected a swing apex above the largest rise of a swing (0.2 m), got 0.19");
  // Every point that passes loads as a run would.
  const SweepSpec fine = expand(path, {"scene.step_height_m=0.1,0.2", "gait.swing_height_m=0.35,0.24"});
  ASSERT_EQ(fine.points.size(), 4u);
  for (const auto& p : fine.points) EXPECT_NO_THROW(loadExperiment(path, runOverrides(fine, p)));
  // A sampled axis is checked at its bounds.
  const std::string sampled = writeExperiment("sweep:\n  mode: random\n  samples: 3\n  parameters:\n    " + kKp +
                                              ": {low: -1, high: 1}\n");
  EXPECT_EQ(expandError(sampled), sampled + ": sweep value 'stabilizer.dcm.kp=-1': key 'stabilizer.dcm.kp': expected a "
                                            "number in [0, 500] 1/s, got -1");
}

// The config each point is checked on (one resolved config, axes set per point) is the config a
// run loads from the file with the point's overrides, leaf for leaf; also with scene.file as an
// axis (every point loaded) and with replicates.
TEST(SweepSpec, PointConfigsEqualWhatARunLoads) {
  const std::string path = writeExperiment("sweep:\n  replicates: 2\n  parameters:\n    " + kKp + ": [3, 5]\n");
  const std::vector<std::vector<std::string>> sweeps = {
      {kHeight + "=0.1,0.15", "gait.stair_mode=both_feet_per_tread,one_foot_per_tread", "gait.swing_height_m=0.35",
       "robot.locked_joints=[NECK_Y]"},
      {"scene.file=assets/scenes/airbus-staircase.yaml,assets/scenes/flat.yaml", "gait.footsteps=flat"},
      // What the gait derives from the scene, per point (SceneDerivation.h): the apex, the timing
      // and the high-rise plan of each rise and mode, nothing at 0.185 m.
      {kHeight + "=0.24,0.185,0.2", "gait.stair_mode=both_feet_per_tread,one_foot_per_tread"},
      // The physics rate of each engine and plant (issue 21), and a rate axis kept as given.
      {"scene.engine=bullet,mujoco", "simulation.plant.model=ideal,realistic"},
      {"scene.engine=mujoco", "scene.physics_rate_hz=1000,2000"}};
  for (const auto& words : sweeps) {
    SCOPED_TRACE(words.front());
    std::vector<std::pair<SweepPoint, std::string>> visited;
    const SweepSpec spec = expandSweep(loadExperiment(path), words, path, [&](const SweepPoint& p, const ExperimentConfig& c) {
      visited.emplace_back(p, resolvedConfigJson(c));
    });
    ASSERT_EQ(visited.size(), spec.points.size()) << "once per run, replicates included";
    for (size_t i = 0; i < visited.size(); ++i) {
      const auto& [point, json] = visited[i];
      EXPECT_EQ(point.index, static_cast<int>(i));
      EXPECT_EQ(point.replicate, static_cast<int>(i % 2));
      EXPECT_EQ(json, resolvedConfigJson(loadExperiment(path, runOverrides(spec, point)))) << describePoint(point);
    }
  }
}

// A sweep over the engine derives each point's physics rate (issue 21); a sweep over the rate runs
// each point at its value and says nothing was derived.
TEST(SweepSpec, PhysicsRateIsDerivedPerPoint) {
  const std::string path = writeExperiment("");
  std::map<std::string, double> rate_of;
  std::vector<std::string> lines;
  const auto visit = [&](const SweepPoint&, const ExperimentConfig& c) {
    rate_of[c.scene.engine + " " + jsonNumber(c.scene.physics_rate_hz)] = c.scene.physics_rate_hz;
    lines.insert(lines.end(), c.derived.begin(), c.derived.end());
  };
  expandSweep(loadExperiment(path), {"scene.engine=bullet,mujoco"}, path, visit);
  const PlantConfig realistic;
  EXPECT_EQ(rate_of, (std::map<std::string, double>{
                         {"bullet " + jsonNumber(convergedPhysicsRate("bullet", realistic)->rate_hz),
                          convergedPhysicsRate("bullet", realistic)->rate_hz},
                         {"mujoco " + jsonNumber(convergedPhysicsRate("mujoco", realistic)->rate_hz),
                          convergedPhysicsRate("mujoco", realistic)->rate_hz}}));
  ASSERT_EQ(lines.size(), 1u) << "the MuJoCo point's rate, Bullet's unchanged";
  EXPECT_EQ(lines[0].rfind("scene.physics_rate_hz = ", 0), 0u) << lines[0];

  rate_of.clear();
  lines.clear();
  expandSweep(loadExperiment(path), {"scene.engine=mujoco", "scene.physics_rate_hz=1000,4000"}, path, visit);
  EXPECT_EQ(rate_of, (std::map<std::string, double>{{"mujoco 1000", 1000.0}, {"mujoco 4000", 4000.0}}));
  EXPECT_TRUE(lines.empty()) << lines.front();
}

// streamSweep hands on the points expandSweep lists, in order with the same configs, keeping none.
TEST(SweepSpec, StreamedPointsAreTheListedOnes) {
  const std::string path = writeExperiment("sweep:\n  mode: lhs\n  samples: 5\n  replicates: 2\n  parameters:\n    " + kKp +
                                           ": {low: 1, high: 20}\n");
  const std::vector<std::string> words = {kHeight + "=0.1,0.15"};
  std::vector<std::string> listed, streamed;
  const SweepSpec spec = expandSweep(loadExperiment(path), words, path, [&](const SweepPoint& p, const ExperimentConfig& c) {
    listed.push_back(describePoint(p) + " " + resolvedConfigJson(c));
  });
  const SweepSpec stream = streamSweep(loadExperiment(path), words, path, [&](const SweepPoint& p, const ExperimentConfig& c) {
    streamed.push_back(describePoint(p) + " " + resolvedConfigJson(c));
  });
  EXPECT_EQ(spec.points.size(), 10u);
  EXPECT_EQ(spec.runs, 10);
  EXPECT_TRUE(stream.points.empty());
  EXPECT_EQ(stream.runs, 10);
  EXPECT_EQ(stream.fixed_overrides, spec.fixed_overrides);
  EXPECT_EQ(streamed, listed);
}

TEST(SweepSpec, EmptySweepsAreRejected) {
  const std::string list = writeExperiment("sweep:\n  parameters:\n    " + kKp + ": []\n");
  EXPECT_EQ(expandError(list), list + ": sweep parameter 'stabilizer.dcm.kp': empty sweep: expected at least one value");
  const std::string zero = writeExperiment("sweep:\n  mode: random\n  samples: 0\n  parameters:\n    " + kKp +
                                           ": {low: 1, high: 2}\n");
  EXPECT_EQ(expandError(zero), zero + ": key 'sweep.samples': empty sweep: expected a positive integer, got 0");
  EXPECT_EQ(expandError(writeExperiment(""), {kKp + "=[]"}),
            "command line: sweep parameter 'stabilizer.dcm.kp': empty sweep: expected at least one value");
}

TEST(SweepSpec, ModeAndSamplingErrors) {
  const std::string mode = writeExperiment("sweep:\n  mode: sobol\n");
  EXPECT_EQ(expandError(mode), mode + ": key 'sweep.mode': expected 'grid', 'zip', 'random' or 'lhs', got sobol");
  const std::string no_high = writeExperiment("sweep:\n  mode: lhs\n  samples: 4\n  parameters:\n    " + kKp +
                                              ": {low: 1}\n");
  EXPECT_EQ(expandError(no_high), no_high + ": sweep parameter 'stabilizer.dcm.kp': missing 'high': expected {low: a, "
                                            "high: b} or {low: a, high: b, log: true} with numbers low < high");
  const std::string reversed = writeExperiment("sweep:\n  mode: random\n  samples: 4\n  parameters:\n    " + kKp +
                                               ": {low: 3, high: 1}\n");
  EXPECT_EQ(expandError(reversed), reversed + ": sweep parameter 'stabilizer.dcm.kp': expected {low: a, high: b} or "
                                              "{low: a, high: b, log: true} with numbers low < high, got low 3, high 1");
  const std::string log = writeExperiment("sweep:\n  mode: random\n  samples: 4\n  parameters:\n    " + kKp +
                                          ": {low: 0, high: 1, log: true}\n");
  EXPECT_EQ(expandError(log), log + ": sweep parameter 'stabilizer.dcm.kp': expected low > 0 with log: true, got low 0");
  const std::string no_samples = writeExperiment("sweep:\n  mode: random\n  parameters:\n    " + kKp +
                                                 ": {low: 1, high: 2}\n");
  EXPECT_EQ(expandError(no_samples),
            no_samples + ": key 'sweep.samples': expected a positive integer for mode random, got nothing");
  const std::string interval_in_grid = writeExperiment("sweep:\n  parameters:\n    " + kKp + ": {low: 1, high: 2}\n");
  EXPECT_EQ(expandError(interval_in_grid),
            interval_in_grid + ": sweep parameter 'stabilizer.dcm.kp': {low, high} needs mode random or lhs (mode is "
                               "grid): expected a list, range(start, stop, step), linspace(start, stop, n) or "
                               "logspace(a, b, n)");
  const std::string zero_replicates = writeExperiment("sweep:\n  replicates: 0\n");
  EXPECT_EQ(expandError(zero_replicates), zero_replicates + ": key 'sweep.replicates': expected an integer in [1, 10000], got 0");
  EXPECT_EQ(expandError(writeExperiment("sweep:\n  replicates: 2\n"), {"simulation.seed=1,2"}),
            "command line: sweep parameter 'simulation.seed': expected no seed axis with sweep.replicates > 1 "
            "(replicates set simulation.seed)");
}

// Lists and run counts are bounded by their lengths before any value is read or point built: before,
// a 1.5 M-value list took 3 GB and 38 s to reach the 10^6-point refusal.
TEST(SweepSpec, ListsAndRunCountsAreBoundedBeforeBuilding) {
  std::string many = "[1";
  for (int i = 1; i <= 100000; ++i) many += ", 1";
  const std::string section = writeExperiment("sweep:\n  parameters:\n    " + kKp + ": " + many + "]\n");
  EXPECT_EQ(expandError(section), section + ": sweep parameter 'stabilizer.dcm.kp': expected at most 100000 values, got 100001");
  std::string commas = "1";
  for (int i = 1; i <= 100000; ++i) commas += ",1";
  EXPECT_EQ(expandError(writeExperiment(""), {kKp + "=" + commas}),
            "command line: sweep parameter 'stabilizer.dcm.kp': expected at most 100000 values, got 100001");
  // Replicates count: 10^6 points of two replicates are 2 10^6 runs.
  const std::string replicated = writeExperiment("sweep:\n  replicates: 2\n");
  EXPECT_EQ(expandError(replicated, {kKp + "=linspace(1, 10, 1000)", kKi + "=linspace(1, 10, 1000)"}),
            replicated + ": sweep: expected at most 1000000 runs, got 1000000 points x 2 replicates");
  const std::string sampled = writeExperiment("sweep:\n  mode: random\n  samples: 1000000\n  replicates: 10000\n  parameters:\n    " +
                                              kKp + ": {low: 1, high: 2}\n");
  EXPECT_EQ(expandError(sampled), sampled + ": sweep: expected at most 1000000 runs, got 1000000 points x 10000 replicates");
  const std::string grid = writeExperiment("");
  EXPECT_EQ(expandError(grid, {kKp + "=linspace(1, 10, 1001)", kKi + "=linspace(1, 10, 1000)"}),
            grid + ": sweep: expected at most 1000000 grid points");
}

// -0 and 0 are one value: one override text, so one point.
TEST(SweepSpec, NegativeZeroIsZero) {
  const SweepSpec spec = expand(writeExperiment(""), {"stabilizer.admittance.com_x=-0,0,-0.0"});
  EXPECT_EQ(valuesOf(spec, "stabilizer.admittance.com_x"), (std::vector<std::string>{"0", "0", "0"}));
}

}  // namespace
}  // namespace stairlab
