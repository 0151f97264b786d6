#include "runner/sim/MetricsAccumulator.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <span>

#include "runner/common/Statistics.h"
#include "runner/sim/SimWorld.h"
#include "stabilizer/DcmOscillation.h"
#include "stabilizer/WalkingController.h"

namespace stairlab {
namespace {

// A swing counts as completed, and a foot as on its final contact, within this distance [m].
constexpr double kContactTolerance_m = 0.03;
// Slip is measured from this long after a contact began [s] (the landing settles first).
constexpr double kSlipSettle_s = 0.1;

}  // namespace

MetricsAccumulator::MetricsAccumulator(const RobotModel& model, const FootstepPlan& plan, const SimWorld& world,
                                       const StairGeometry& stairs, int control_steps, double control_period_s,
                                       int physics_per_control)
    : model_(model), plan_(plan), world_(world), shanks_(world.simModel(), stairs), control_period_s_(control_period_s) {
  const RobotModel& sim = world.simModel();
  sim_lsole_ = sim.requireFrame("l_sole");
  sim_rsole_ = sim.requireFrame("r_sole");
  knees_[0] = model.jointIndex("L_KNEE_P");
  knees_[1] = model.jointIndex("R_KNEE_P");
  m_.knee_velocity_limit_rad_s = std::min(model.joints[knees_[0]].velocity_limit_rad_s, model.joints[knees_[1]].velocity_limit_rad_s);
  m_.steps_planned = plan.numSteps();
  m_.plan_duration_s = plan.duration_s();
  m_.min_shank_clearance_m = m_.min_swing_shank_clearance_m = std::numeric_limits<double>::infinity();
  cycle_ms_.reserve(control_steps);
  walking_dcm_error_.reserve(control_steps);
  physics_ms_.reserve(static_cast<size_t>(control_steps) * physics_per_control);
  slip_anchor_left_ = solePosition(sim_lsole_);
  slip_anchor_right_ = solePosition(sim_rsole_);
}

Eigen::Vector3d MetricsAccumulator::solePosition(int frame) const {
  const RobotModel& sim = world_.simModel();
  return (world_.bodyPose(sim.frames[frame].body) * sim.frames[frame].X_body_frame).translation();
}

void MetricsAccumulator::addCycle(double cycle_ms, const ControllerDiagnostics& d) {
  controller_s_ += cycle_ms * 1e-3;
  cycle_ms_.push_back(cycle_ms);
  const SensorReadings& s = world_.sensors();
  const GroundTruth& truth = world_.truth();
  const double t = world_.time();

  const Eigen::Vector2d dcm_error = (d.dcm_ref_W - d.dcm_measured_W).head<2>();
  const double dcm_err = dcm_error.norm();
  dcm_sq_ += dcm_err * dcm_err;
  m_.dcm_error_max_m = std::max(m_.dcm_error_max_m, dcm_err);
  const double offset = (d.zmp_qp_W - d.zmp_ref_W).head<2>().norm();
  offset_sq_ += offset * offset;
  const double com_err = (d.com_ref_W - d.com_measured_W).norm();
  com_sq_ += com_err * com_err;
  ++samples_;
  if (d.zmp_measured_valid) {
    const double zmp_err = (d.zmp_measured_W - d.zmp_qp_W).head<2>().norm();
    zmp_sq_ += zmp_err * zmp_err;
    m_.zmp_error_max_m = std::max(m_.zmp_error_max_m, zmp_err);
    ++zmp_samples_;
  }
  double power = 0.0;
  for (int j = 0; j < model_.numJoints(); ++j)
    power += std::max(0.0, truth.joint_torques_nm[j] * s.joint_velocities_rad_s[j]);
  m_.peak_mech_power_w = std::max(m_.peak_mech_power_w, power);
  m_.base_tilt_max_rad = std::max(m_.base_tilt_max_rad, tiltFromVertical(truth.base_orientation_W));
  for (int j : knees_) {
    m_.max_knee_torque_nm = std::max(m_.max_knee_torque_nm, std::abs(truth.joint_torques_nm[j]));
    m_.max_knee_velocity_rad_s = std::max(m_.max_knee_velocity_rad_s, std::abs(s.joint_velocities_rad_s[j]));
  }

  const GaitPhase phase = phaseAt(plan_, std::min(t, plan_.duration_s() - 1e-9));
  if (phase.kind == PhaseKind::kSingleSupport) walking_ = true;
  const ShankClearance::Reading shanks = shanks_.measure(world_);
  for (const bool left : {true, false}) {
    const double clearance = left ? shanks.left_m : shanks.right_m;
    if (clearance < m_.min_shank_clearance_m) {
      m_.min_shank_clearance_m = clearance;
      m_.min_shank_clearance_time_s = t;
      m_.min_shank_clearance_tread = left ? shanks.left_tread : shanks.right_tread;
    }
    if (phase.kind == PhaseKind::kSingleSupport && (phase.swing_foot == Foot::kLeft) == left)
      m_.min_swing_shank_clearance_m = std::min(m_.min_swing_shank_clearance_m, clearance);
  }
  if (walking_) {
    walking_sums_.dcm_sq += dcm_err * dcm_err;
    ++walking_sums_.samples;
    assert(walking_dcm_error_.size() < walking_dcm_error_.capacity());  // reserved: one per cycle
    walking_dcm_error_.push_back(dcm_error);
    if (d.zmp_measured_valid) {
      const double zmp_err = (d.zmp_measured_W - d.zmp_qp_W).head<2>().norm();
      walking_sums_.zmp_sq += zmp_err * zmp_err;
      ++walking_sums_.zmp_samples;
    }
  }
  if (d.touchdowns != touchdowns_seen_) {
    touchdowns_seen_ = d.touchdowns;
    walking_at_touchdown_ = walking_sums_;
    walking_dcm_at_touchdown_ = walking_dcm_error_.size();
  }
  countStep(phase, t);
  const GaitPhase settled = phaseAt(plan_, std::max(0.0, t - kSlipSettle_s));
  const int lc = phase.left_contact == settled.left_contact ? phase.left_contact : -1;
  const int rc = phase.right_contact == settled.right_contact ? phase.right_contact : -1;
  trackSlip(lc, left_contact_id_, slip_anchor_left_, sim_lsole_);
  trackSlip(rc, right_contact_id_, slip_anchor_right_, sim_rsole_);
}

// A single support that ends with its swing sole within kContactTolerance_m of the planned
// contact as seen from the stance sole: the step the stabilizer made, whatever drift the stance
// foot inherited from earlier steps (no sensor of the robot sees that drift, and the plan is
// followed open loop in the world, as the paper's is). The world-frame miss is kept apart.
void MetricsAccumulator::countStep(const GaitPhase& phase, double t) {
  if (phase.index == last_phase_index_) return;
  if (last_phase_index_ >= 0 && previous_.kind == PhaseKind::kSingleSupport) {
    const bool left_swings = previous_.swing_foot == Foot::kLeft;
    const Eigen::Vector3d swing = solePosition(left_swings ? sim_lsole_ : sim_rsole_);
    const Eigen::Vector3d stance = solePosition(left_swings ? sim_rsole_ : sim_lsole_);
    const Eigen::Vector3d target = plan_.contacts[previous_.swing_to_contact].pose_W.translation();
    const Eigen::Vector3d support = plan_.contacts[previous_.support_contact].pose_W.translation();
    const double miss = ((swing - stance) - (target - support)).norm();
    m_.landing_error_max_m = std::max(m_.landing_error_max_m, miss);
    m_.landing_drift_max_m = std::max(m_.landing_drift_max_m, (swing - target).norm());
    if (miss < kContactTolerance_m) {
      ++m_.steps_completed;
      if (m_.steps_completed == m_.steps_planned) m_.climb_time_s = t;
    }
  }
  last_phase_index_ = phase.index;
  previous_ = phase;
}

// Horizontal drift of a sole since its current contact began (-1: no settled contact).
void MetricsAccumulator::trackSlip(int contact, int& current, Eigen::Vector3d& anchor, int frame) {
  const Eigen::Vector3d p = solePosition(frame);
  if (contact != current) {
    current = contact;
    anchor = p;
    return;
  }
  if (contact >= 0) m_.foot_slip_max_m = std::max(m_.foot_slip_max_m, (p - anchor).head<2>().norm());
}

ClosedLoopMetrics MetricsAccumulator::finish(const std::string& fall_reason, const ControllerDiagnostics& d,
                                             double wall_time_s) const {
  ClosedLoopMetrics m = m_;
  if (!std::isfinite(m.min_shank_clearance_m)) m.min_shank_clearance_m = 0.0;  // no cycle, or no shank shapes
  if (!std::isfinite(m.min_swing_shank_clearance_m)) m.min_swing_shank_clearance_m = 0.0;
  if (!fall_reason.empty()) {
    m.fell = 1;
    m.fall_time_s = world_.time();
    m.fall_reason = fall_reason;
  }
  const auto& c = plan_.contacts;
  auto near = [&](const Contact& contact) {
    const int frame = contact.foot == Foot::kLeft ? sim_lsole_ : sim_rsole_;
    return (solePosition(frame) - contact.pose_W.translation()).norm() < kContactTolerance_m;
  };
  m.feet_on_final_contacts = !m.fell && near(c[c.size() - 2]) && near(c[c.size() - 1]) ? 1 : 0;
  if (m.steps_completed == m.steps_planned) m.climb_time_s = d.last_touchdown_time_s;  // measured, not planned
  m.touchdown_force_peak_n = d.touchdown_force_peak_n;
  m.qp_failures = d.wrench_qp_failures;
  m.mpc_failures = d.mpc_failures;
  m.ik_failures = d.ik_failures;
  if (samples_ > 0) {
    m.dcm_error_rms_m = std::sqrt(dcm_sq_ / samples_);
    m.zmp_offset_rms_m = std::sqrt(offset_sq_ / samples_);
    m.com_error_rms_m = std::sqrt(com_sq_ / samples_);
  }
  if (zmp_samples_ > 0) m.zmp_error_rms_m = std::sqrt(zmp_sq_ / zmp_samples_);
  const Sums& w = walking_at_touchdown_;
  if (w.samples > 0) m.dcm_error_rms_walking_m = std::sqrt(w.dcm_sq / w.samples);
  if (w.zmp_samples > 0) m.zmp_error_rms_walking_m = std::sqrt(w.zmp_sq / w.zmp_samples);
  const DcmOscillation oscillation =
      dcmOscillation(std::span(walking_dcm_error_.data(), walking_dcm_at_touchdown_), control_period_s_);
  m.dcm_error_hf_rms_m = oscillation.hf_rms_m;
  m.dcm_error_peak_hz = oscillation.peak_hz;
  m.ctrl_cycle_median_ms = quantile(cycle_ms_, 0.5);
  m.ctrl_cycle_p99_ms = quantile(cycle_ms_, 0.99);
  m.physics_step_median_ms = quantile(physics_ms_, 0.5);
  m.wall_time_s = wall_time_s;
  m.realtime_factor = wall_time_s > 0 ? world_.time() / wall_time_s : 0.0;
  m.controller_share = wall_time_s > 0 ? controller_s_ / wall_time_s : 0.0;
  return m;
}

}  // namespace stairlab
