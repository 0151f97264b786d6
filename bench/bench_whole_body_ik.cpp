// One whole-body IK cycle on HRP-4 with every task slot active (both feet, CoM, chest, pelvis,
// posture) and moving targets: task assembly, J̇v, QP solve and integration. Median over
// repetitions, in microseconds (target <= 60 us; the paper's IK QP took 0.4 +- 0.1 ms with LSSOL).
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <string>

#include "stabilizer/WholeBodyIk.h"
#include "tests/Hrp4HalfSitting.h"

namespace stairlab {
namespace {


// Single support on the left foot, right foot swinging up and forward, CoM swaying, chest pitched:
// all six slots active, targets changing every cycle so that the joint-limit active set is real.
void BM_WholeBodyIkCycle(benchmark::State& state) {
  const RobotModel model = loadRobotModel(std::string(STAIRLAB_SOURCE_DIR) + "/assets/hrp4/hrp4.urdf");
  Configuration q0(model);
  q0.base_position_W = Eigen::Vector3d(0.0, 0.0, 0.75);
  q0.joints_rad = test_support::readHalfSitting(model);
  WholeBodyIk ik(model, IkConfig{}, q0);
  const Eigen::Isometry3d L0 = framePose(model, ik.kinematics(), ik.leftFoot().frame);
  const Eigen::Isometry3d R0 = framePose(model, ik.kinematics(), ik.rightFoot().frame);
  const Eigen::Vector3d c0 = centerOfMass(ik.kinematics());
  ik.setFootContact(Foot::kLeft, L0, Vector6d::Zero(), true);
  ik.setChestPitch(0.2);
  const double dt = ik.config().ik_dt_s;
  long k = 0;
  for (auto _ : state) {
    const double t = dt * static_cast<double>(k++ % 400);  // 2 s period, then state reset below
    const double s = 0.5 - 0.5 * std::cos(std::numbers::pi * t);
    Eigen::Isometry3d R = R0;
    R.translation() += Eigen::Vector3d(0.2 * s, 0.0, 0.1 * std::sin(std::numbers::pi * s));
    Vector6d vel = Vector6d::Zero();
    vel[3] = 0.2 * 0.5 * std::numbers::pi * std::sin(std::numbers::pi * t);
    ik.setFootSwing(Foot::kRight, R, vel, Vector6d::Zero());
    ik.com().target_position_W = c0 + Eigen::Vector3d(0.0, 0.05 * s, 0.0);
    if (k % 400 == 0) {
      state.PauseTiming();
      ik.reset(q0);
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(ik.solve());
  }
  state.counters["failures"] = ik.failureCount();
}
BENCHMARK(BM_WholeBodyIkCycle)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace stairlab
