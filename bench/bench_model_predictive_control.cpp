// Time per MPC solve (QP assembly + solveWithFactor + preview update) on the previews of a
// receding-horizon straight walk; the paper reports 0.3 +- 0.1 ms with QLD.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "stabilizer/ModelPredictiveControl.h"

namespace stairlab {
namespace {

constexpr double kComHeight_m = 0.78;
constexpr double kHalfLength_m = 0.112;
constexpr double kHalfWidth_m = 0.065;

SoleRectangle sole(double x, double y) { return SoleRectangle{{x, y}, 0.0, kHalfLength_m, kHalfWidth_m}; }

// Previews of a four-step walk (initial DS 0.6 s, SS 0.8 s, DS 0.2 s, final DS 0.6 s), each
// starting from the state reached by the receding horizon itself.
std::vector<MpcPreview> walkPreviews(const MpcConfig& config) {
  const std::vector<SoleRectangle> f = {sole(0.0, -0.09), sole(0.0, 0.09),  sole(0.2, -0.09),
                                        sole(0.4, 0.09),  sole(0.6, -0.09), sole(0.6, 0.09)};
  struct Phase {
    double end_s;
    int a, b;  // b < 0: single support on a
    Eigen::Vector2d from, to;
  };
  std::vector<Phase> phases;
  double t = 0.6;
  phases.push_back({t, 0, 1, 0.5 * (f[0].center_W + f[1].center_W), f[1].center_W});
  for (int s = 1; s <= 4; ++s) {
    t += 0.8;
    phases.push_back({t, s, -1, f[s].center_W, f[s].center_W});
    if (s < 4) {
      t += 0.2;
      phases.push_back({t, s, s + 1, f[s].center_W, f[s + 1].center_W});
    }
  }
  const Eigen::Vector2d mid = 0.5 * (f[4].center_W + f[5].center_W);
  t += 0.6;
  phases.push_back({t, 4, 5, f[4].center_W, mid});
  const double duration = t;

  ModelPredictiveControl mpc(config, kComHeight_m);
  MpcPreview p;
  p.resize(config.mpc_horizon_steps);
  HorizontalComState state;
  std::vector<MpcPreview> previews;
  const double T = config.mpc_sampling_s;
  for (int n = 0; n * T < duration; ++n) {
    p.start_time_s = n * T;
    p.initial = state;
    for (int k = 1; k <= p.numSteps(); ++k) {
      const double tk = (n + k) * T + 1e-9;
      double start = 0.0;
      const Phase* ph = nullptr;
      for (const Phase& q : phases) {
        if (tk < q.end_s) {
          ph = &q;
          break;
        }
        start = q.end_s;
      }
      auto& poly = p.support[static_cast<std::size_t>(k - 1)];
      if (ph == nullptr) {
        p.zmp_ref_W.col(k - 1) = mid;
        poly = supportPolygon(f[4], f[5]);
      } else {
        const double s = std::min(1.0, (tk - start) / (ph->end_s - start));
        p.zmp_ref_W.col(k - 1) = (1 - s) * ph->from + s * ph->to;
        poly = ph->b < 0 ? supportPolygon(f[ph->a]) : supportPolygon(f[ph->a], f[ph->b]);
      }
      p.com_velocity_ref_W.col(k - 1).setZero();
    }
    previews.push_back(p);
    if (mpc.solve(p) != QpStatus::kSolved) break;
    state = mpc.sampleStates()[1];
  }
  return previews;
}

void BM_MpcSolveWalk(benchmark::State& bench_state) {
  const MpcConfig config;
  const std::vector<MpcPreview> previews = walkPreviews(config);
  ModelPredictiveControl mpc(config, kComHeight_m);
  for (const MpcPreview& p : previews) mpc.solve(p);  // warm-up
  std::size_t i = 0;
  for (auto _ : bench_state) {
    benchmark::DoNotOptimize(mpc.solve(previews[i]));
    i = (i + 1) % previews.size();
  }
  bench_state.counters["failed"] = mpc.numFailedSolves();
  bench_state.counters["previews"] = static_cast<double>(previews.size());
}
BENCHMARK(BM_MpcSolveWalk)->Unit(benchmark::kMicrosecond)->Repetitions(10)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace stairlab
