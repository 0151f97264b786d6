// The closed loop's metrics, accumulated cycle by cycle: tracking errors, torques and power,
// completed steps, foot slip and timings, folded into ClosedLoopMetrics at the end of the run.
// Sole positions come from the simulated world (ground truth); nothing here feeds the controller.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "runner/config/ClosedLoopMetrics.h"
#include "runner/sim/ShankClearance.h"
#include "stabilizer/FootstepPlan.h"

namespace stairlab {

class SimWorld;
struct ControllerDiagnostics;
struct RobotModel;

class MetricsAccumulator {
 public:
  // `model` is the controller's (its joint order is the world's); `stairs` the scene the world
  // was built from; all four must outlive this.
  // Reserves room for `control_steps` cycles of `control_period_s` [s], `physics_per_control`
  // physics steps each: the walking part's DCM error is kept sample by sample (for its
  // oscillation, stabilizer/DcmOscillation.h), at most one per cycle.
  MetricsAccumulator(const RobotModel& model, const FootstepPlan& plan, const SimWorld& world,
                     const StairGeometry& stairs, int control_steps, double control_period_s, int physics_per_control);

  // Wall times of every physics step [ms], appended by the loop that steps the world.
  std::vector<double>& physicsStepTimes() { return physics_ms_; }

  // One control cycle that took `cycle_ms` of controller wall time, the world now at its end.
  // Allocates nothing.
  void addCycle(double cycle_ms, const ControllerDiagnostics& d);

  // The metrics of the run: `fall_reason` empty when it did not fall (else fallen at the world's
  // current time), `d` the controller's last diagnostics, `wall_time_s` the run's wall time.
  ClosedLoopMetrics finish(const std::string& fall_reason, const ControllerDiagnostics& d, double wall_time_s) const;

 private:
  Eigen::Vector3d solePosition(int frame) const;
  void countStep(const GaitPhase& phase, double t);
  void trackSlip(int contact, int& current, Eigen::Vector3d& anchor, int frame);

  const RobotModel& model_;
  const FootstepPlan& plan_;
  const SimWorld& world_;
  ShankClearance shanks_;
  int sim_lsole_ = -1, sim_rsole_ = -1;
  int knees_[2] = {-1, -1};
  ClosedLoopMetrics m_;
  std::vector<double> cycle_ms_, physics_ms_;
  double dcm_sq_ = 0.0, zmp_sq_ = 0.0, offset_sq_ = 0.0, com_sq_ = 0.0, controller_s_ = 0.0;
  int samples_ = 0, zmp_samples_ = 0;
  // The walking part: from the first swing on; folded at each detected touchdown, so that what
  // finish() reports ends at the last one.
  struct Sums {
    double dcm_sq = 0.0, zmp_sq = 0.0;
    int samples = 0, zmp_samples = 0;
  };
  bool walking_ = false;
  int touchdowns_seen_ = 0;
  Sums walking_sums_, walking_at_touchdown_;
  // (ξ_d − ξ_m).xy of each walking cycle [m], and how many of them the part ends with.
  std::vector<Eigen::Vector2d> walking_dcm_error_;
  size_t walking_dcm_at_touchdown_ = 0;
  double control_period_s_ = 0.0;
  int last_phase_index_ = -1;
  GaitPhase previous_{};
  Eigen::Vector3d slip_anchor_left_, slip_anchor_right_;
  int left_contact_id_ = -2, right_contact_id_ = -2;
};

}  // namespace stairlab
