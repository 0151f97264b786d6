// Wrench distribution QP solve times (paper: 0.3 +- 0.1 ms for the QP in double support on HRP-4's
// CPU). Median over repetitions, in microseconds.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "stabilizer/WrenchDistribution.h"

namespace stairlab {
namespace {

constexpr double kHalfLengthM = 0.112;
constexpr double kHalfWidthM = 0.065;
constexpr double kWeightN = 39.0 * 9.81;

struct Case {
  Wrench w_des_Z;
  double rho;
};

// A fixed, seeded set of desired wrenches (ZMPs inside and outside the support area) cycled
// through, so that the active set changes from call to call as in a walking double support.
std::vector<Case> makeCases() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Case> cases(64);
  for (Case& c : cases) {
    const double zmp_x = 0.15 * u(rng);
    const double zmp_y = 0.15 * u(rng);
    c.w_des_Z << zmp_y * kWeightN, -zmp_x * kWeightN, 2.0 * u(rng), 20.0 * u(rng), 20.0 * u(rng),
        kWeightN * (1.0 + 0.2 * u(rng));
    c.rho = 0.5 + 0.5 * u(rng);
  }
  return cases;
}

Eigen::Isometry3d footPose(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

void BM_DoubleSupport(benchmark::State& state) {
  const std::vector<Case> cases = makeCases();
  Eigen::Isometry3d X_C_A = Eigen::Isometry3d::Identity();
  X_C_A.translation() = Eigen::Vector3d(-0.015, 0.0, 0.0);
  WrenchDistributor distributor(WrenchDistributionConfig{}, kHalfLengthM, kHalfWidthM, X_C_A, X_C_A);
  const Eigen::Isometry3d X_W_LC = footPose(0.24, 0.09, 0.185);
  const Eigen::Isometry3d X_W_RC = footPose(0.0, -0.09, 0.0);
  const Eigen::Vector3d p_ref_W(0.12, 0.0, 0.0925);
  WrenchDistributionResult result;
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cases[i++ % cases.size()];
    distributor.distributeDoubleSupport(c.w_des_Z, p_ref_W, X_W_LC, X_W_RC, c.rho, result);
    benchmark::DoNotOptimize(result);
  }
  state.counters["failures"] = distributor.failureCount();
}
BENCHMARK(BM_DoubleSupport)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

void BM_SingleSupport(benchmark::State& state) {
  const std::vector<Case> cases = makeCases();
  WrenchDistributor distributor(WrenchDistributionConfig{}, kHalfLengthM, kHalfWidthM);
  const Eigen::Isometry3d X_W_C = footPose(0.0, 0.0, 0.0);
  WrenchDistributionResult result;
  std::size_t i = 0;
  for (auto _ : state) {
    const Case& c = cases[i++ % cases.size()];
    distributor.distributeSingleSupport(Foot::kLeft, c.w_des_Z, Eigen::Vector3d::Zero(), X_W_C, result);
    benchmark::DoNotOptimize(result);
  }
  state.counters["failures"] = distributor.failureCount();
}
BENCHMARK(BM_SingleSupport)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace stairlab
