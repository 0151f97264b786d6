// QpSolver::solve() timings on the two shapes that run every control cycle: the double-support
// wrench distribution (n = 12, 34 inequalities) and an MPC-size problem (n = 32, 4 equalities,
// 100 inequalities). Problems are drawn once from a seeded RNG and cycled through.
#include "stabilizer/QpSolver.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "tests/QpTestProblems.h"

namespace stairlab {
namespace {

using namespace qp_test_problems;

void runSolves(benchmark::State& state, const std::vector<QpProblem>& problems, int n, int m_eq,
               int m_in) {
  QpSolver solver;
  solver.reserve(n, m_eq, m_in);
  QpSolution solution;
  solver.solve(problems[0], solution);  // warm-up: sizes the solution vectors
  std::size_t i = 0;
  int iterations = 0;
  for (auto _ : state) {
    const QpStatus status = solver.solve(problems[i], solution);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(solution.x.data());
    iterations += solution.iterations;
    i = (i + 1) % problems.size();
  }
  state.counters["active_set_changes"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

void BM_WrenchDistribution(benchmark::State& state) {
  std::mt19937 rng(1);
  std::vector<QpProblem> problems;
  for (int i = 0; i < 64; ++i) problems.push_back(wrenchProblem(rng));
  runSolves(state, problems, 12, 0, 34);
}
BENCHMARK(BM_WrenchDistribution)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

void BM_MpcSize(benchmark::State& state) {
  std::mt19937 rng(2);
  std::vector<QpProblem> problems;
  for (int i = 0; i < 64; ++i) problems.push_back(mpcProblem(rng));
  runSolves(state, problems, 32, 4, 100);
}
BENCHMARK(BM_MpcSize)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace stairlab
