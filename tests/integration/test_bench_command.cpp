// `stairlab bench --json` on a 2 s recording of the Airbus staircase: one flat object holding
// every figure, each positive, each 99th percentile at least its median. No timing thresholds.
#include <map>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "runner/cli/BenchCommand.h"

namespace stairlab {
namespace {

// The flat object's "key": number pairs (JsonObject writes one per line).
std::map<std::string, double> numbers(const std::string& json) {
  std::map<std::string, double> out;
  const std::regex pair("\"([a-z0-9_]+)\": (-?[0-9.eE+-]+)");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), pair); it != std::sregex_iterator(); ++it)
    out[(*it)[1]] = std::stod((*it)[2]);
  return out;
}

TEST(BenchCommand, JsonHasEveryFigurePositiveAndP99AtLeastMedian) {
  testing::internal::CaptureStdout();
  const int code = runBenchCommand(true, 2.0);
  const std::string text = testing::internal::GetCapturedStdout();
  ASSERT_EQ(code, 0);
  const std::map<std::string, double> figures = numbers(text);

  const char* keys[] = {"ctrl_cycle_median_us",   "ctrl_cycle_p99_us",   "wrench_qp_ds_median_us",
                        "wrench_qp_ds_p99_us",    "wrench_qp_ss_median_us", "mpc_solve_median_us",
                        "mpc_solve_p99_us",       "ik_median_us",        "ik_p99_us",
                        "observer_median_us",     "physics_step_median_us", "physics_step_mujoco_median_us",
                        "stand_step_ideal_median_us", "stand_step_realistic_median_us", "stand_step_mujoco_median_us", "runs_per_core_hour_bullet",
                        "runs_per_core_hour_mujoco", "cycles", "repetitions"};
  for (const char* key : keys) {
    ASSERT_TRUE(figures.count(key)) << key << " missing from:\n" << text;
    EXPECT_GT(figures.at(key), 0.0) << key;
  }
  EXPECT_EQ(figures.size(), std::size(keys)) << "unexpected keys in:\n" << text;
  for (const char* figure : {"ctrl_cycle", "wrench_qp_ds", "mpc_solve", "ik"})
    EXPECT_GE(figures.at(std::string(figure) + "_p99_us"), figures.at(std::string(figure) + "_median_us")) << figure;

  // 2 s at the paper's 5 ms control period; three timed replays.
  EXPECT_EQ(figures.at("cycles"), 400.0);
  EXPECT_EQ(figures.at("repetitions"), 3.0);
}

}  // namespace
}  // namespace stairlab
