#include "stabilizer/WalkingController.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace stairlab {
namespace {

using Clock = std::chrono::steady_clock;

double microseconds(Clock::time_point since) {
  return std::chrono::duration<double, std::micro>(Clock::now() - since).count();
}

SoleRectangle soleOf(const Contact& c) {
  SoleRectangle r;
  r.center_W = c.pose_W.translation().head<2>();
  const Eigen::Vector3d x = c.pose_W.linear().col(0);
  r.yaw_rad = std::atan2(x.y(), x.x());
  r.half_length_m = c.half_length_m;
  r.half_width_m = c.half_width_m;
  return r;
}

// ZYX yaw of a rotation: heading of its x axis in the horizontal plane.
double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

Eigen::Vector3d lerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) { return a + s * (b - a); }

}  // namespace

WalkingController::WalkingController(const RobotModel& model, const FootstepPlan& plan,
                                     const Eigen::VectorXd& half_sitting, const GaitSection& gait,
                                     const StabilizerConfig& config, double control_period_s)
    : model_(model),
      plan_(plan),
      gait_(gait),
      config_(config),
      dt_(control_period_s),
      omega_(lipmOmega(gait.plan.com_height_m)),
      left_sole_(model.requireFrame(config.ik.ik_left_foot_frame)),
      right_sole_(model.requireFrame(config.ik.ik_right_foot_frame)),
      imu_frame_(model.requireFrame(DcmObserverFrames{}.imu)),
      mpc_(config.mpc, gait.plan.com_height_m),
      observer_(model, config.observer),
      observer_input_(model),
      distributor_(config.wrench, plan.contacts.front().half_length_m, plan.contacts.front().half_width_m),
      ik_(model, [&] {
        IkConfig ik = config.ik;
        ik.ik_dt_s = control_period_s;
        return ik;
      }(), Configuration(model)),
      com_height_(makeComHeightPlan(plan, gait.plan.com_height_m, gait.com_lift)),
      vrp_pattern_(gait.pattern == "dcm_vrp"),
      vrp_plan_(vrp_pattern_ ? makeVrpDcmPlan(plan, gait.plan.com_height_m) : VrpDcmPlan{}),
      estimated_contacts_(plan.contacts.size()),
      model_contacts_(plan.contacts.size()),
      landed_(plan.contacts.size(), 0),
      targets_rad_(half_sitting) {
  preview_.resize(config.mpc.mpc_horizon_steps);
  ik_.posture().target_rad = half_sitting;
}

WalkingController::ZmpReference WalkingController::zmpReferenceAt(double t_s) const {
  // Reference ZMP z_ideal: straight lines between ankle (sole centre) frames during double
  // supports, the support sole's centre during single supports (paper appendix).
  const GaitPhase phase = phaseAt(plan_, t_s);
  const auto& c = plan_.contacts;
  const int last = static_cast<int>(c.size()) - 1;
  ZmpReference ref;
  auto centre = [&](int i) { return Eigen::Vector3d(c[i].pose_W.translation()); };
  switch (phase.kind) {
    case PhaseKind::kSingleSupport:
      ref.zmp_W = centre(phase.support_contact);
      ref.support = supportPolygon(soleOf(c[phase.support_contact]));
      return ref;
    case PhaseKind::kInitialDoubleSupport:
      // To the first support sole; a plan without steps stays at the midpoint (a stand).
      ref.zmp_W = 0.5 * (centre(0) + centre(1));
      if (plan_.numSteps() > 0) ref.zmp_W = lerp(ref.zmp_W, centre(1), phase.progress);
      break;
    case PhaseKind::kDoubleSupport:
      ref.zmp_W = lerp(centre(phase.step), centre(phase.step + 1), phase.progress);
      break;
    case PhaseKind::kFinalDoubleSupport:
      ref.zmp_W = lerp(centre(last - 1), 0.5 * (centre(last - 1) + centre(last)), phase.progress);
      break;
  }
  ref.support = supportPolygon(soleOf(c[phase.left_contact]), soleOf(c[phase.right_contact]));
  return ref;
}

void WalkingController::solvePattern() {
  // Preview from the current reference state (open-loop pattern, not the measured CoM).
  const double T = config_.mpc.mpc_sampling_s;
  preview_.start_time_s = time_s_;
  preview_.initial = mpc_.numSolves() > 0 ? mpc_.stateAt(time_s_) : preview_.initial;
  Eigen::Vector2d previous = zmpReferenceAt(time_s_).zmp_W.head<2>();
  for (int k = 0; k < preview_.numSteps(); ++k) {
    const ZmpReference ref = zmpReferenceAt(time_s_ + (k + 1) * T);
    preview_.zmp_ref_W.col(k) = ref.zmp_W.head<2>();
    preview_.com_velocity_ref_W.col(k) = (ref.zmp_W.head<2>() - previous) / T;
    preview_.support[k] = ref.support;
    previous = ref.zmp_W.head<2>();
  }
  const auto start = Clock::now();
  diag_.mpc_status = mpc_.solve(preview_);
  diag_.mpc_solve_us = microseconds(start);
  diag_.mpc_solved_this_cycle = true;
}

void WalkingController::reset(const Configuration& q) {
  time_s_ = 0.0;
  mpc_ = ModelPredictiveControl(config_.mpc, gait_.plan.com_height_m);
  ik_.reset(q);
  observer_.reset();
  dcm_state_ = DcmFeedbackState{};
  com_admittance_ = ComAdmittanceState{};
  swing_phase_index_ = -1;
  pending_landing_phase_ = -1;
  pending_landing_contact_ = -1;
  touchdown_phase_index_ = -1;
  peak_window_end_s_ = -1.0;
  for (size_t i = 0; i < plan_.contacts.size(); ++i) {
    estimated_contacts_[i] = model_contacts_[i] = plan_.contacts[i].pose_W;
    landed_[i] = i < 2 ? 1 : 0;  // the two initial contacts are where the robot starts
  }
  landing_contact_ = -1;
  targets_rad_ = q.joints_rad;
  KinematicsData data(model_);
  forwardKinematics(model_, q, data);
  preview_.initial = HorizontalComState{};
  preview_.initial.com_W = centerOfMass(data).head<2>();
  if (vrp_pattern_) {
    // At rest with the measured CoM horizontally, at the VRP's height (as the LIPM pattern's CoM).
    const Eigen::Vector3d start(preview_.initial.com_W.x(), preview_.initial.com_W.y(),
                                vrp_plan_.segments.front().vrp_start_W.z());
    startVrpDcmPlan(vrp_plan_, start);
  }
  next_mpc_time_s_ = 0.0;
  diag_ = ControllerDiagnostics{};
}

// Fig. 2, left to right: phase of the plan, walking pattern, observer, touchdown, DCM feedback,
// wrench distribution, whole-body admittance (foot tasks, CoM task), IK; then the diagnostics.
const Eigen::VectorXd& WalkingController::step(const ControllerInput& input) {
  const auto cycle_start = Clock::now();
  beginCycle();
  updatePattern();
  observe(input);
  detectTouchdown();
  dcmFeedback();
  distributeWrench();
  footAdmittance();
  comAdmittance();
  solveIk();
  recordDiagnostics();
  time_s_ += dt_;
  diag_.cycle_us = microseconds(cycle_start);
  return targets_rad_;
}

void WalkingController::beginCycle() {
  Cycle& c = cycle_;
  c.phase = phaseAt(plan_, time_s_);
  c.rho = pressureRatio(plan_, c.phase);
  c.single_support = c.phase.kind == PhaseKind::kSingleSupport;
  c.early_contact = c.single_support && touchdown_phase_index_ == c.phase.index &&
                    config_.touchdown.touchdown_switches_phase;
  diag_.time_s = time_s_;
  diag_.phase = c.phase.kind;
  diag_.step = c.phase.step;
  diag_.pressure_ratio = c.rho;
  diag_.mpc_solved_this_cycle = false;
  diag_.mpc_solve_us = 0.0;
}

// Walking pattern: MPC re-solved every sampling period, read open-loop in between.
void WalkingController::updatePattern() {
  Cycle& c = cycle_;
  if (vrp_pattern_) {
    // 3-D DCM (VrpDcmPlan): the ZMP reference is where the planned force line meets the surface
    // plane of z_ideal, which is the eCMP (the VRP lowered by h); the DCM is c + ċ/ω as observed.
    const VrpDcmState s = vrpDcmStateAt(vrp_plan_, time_s_);
    c.com_ref = s.com_W;
    c.comd_ref = s.comd_W;
    c.comdd_ref = s.comdd_W;
    c.surface_z = zmpReferenceAt(time_s_).zmp_W.z();
    c.zmp_ref = zmpOnPlane(s, c.surface_z);
    c.dcm_ref = s.dcm_W;
    return;
  }
  if (time_s_ >= next_mpc_time_s_ - 1e-9) {
    solvePattern();
    next_mpc_time_s_ += config_.mpc.mpc_sampling_s;
  }
  const HorizontalComState pattern = mpc_.stateAt(time_s_);
  const ComHeightReference height = comHeightAt(com_height_, time_s_);
  c.com_ref = Eigen::Vector3d(pattern.com_W.x(), pattern.com_W.y(), height.height_W_m);
  c.comd_ref = Eigen::Vector3d(pattern.comd_W.x(), pattern.comd_W.y(), height.velocity_mps);
  c.comdd_ref = Eigen::Vector3d(pattern.comdd_W.x(), pattern.comdd_W.y(), height.acceleration_mps2);
  const Eigen::Vector2d zmp_xy = zmpOf(pattern, omega_);
  c.surface_z = zmpReferenceAt(time_s_).zmp_W.z();
  c.zmp_ref = Eigen::Vector3d(zmp_xy.x(), zmp_xy.y(), c.surface_z);
  const Eigen::Vector2d dcm_xy = dcmOf(pattern, omega_);
  c.dcm_ref = Eigen::Vector3d(dcm_xy.x(), dcm_xy.y(), c.com_ref.z());
}

void WalkingController::reanchorLanding(int contact, const Eigen::Vector2d& measured_xy,
                                        const Eigen::Vector2d& model_xy) {
  if (config_.walking.reanchor_landings) {
    estimated_contacts_[contact].translation().head<2>() = measured_xy;
    model_contacts_[contact].translation().head<2>() = model_xy;
  }
  landed_[contact] = 1;
  if (landing_contact_ == contact) landing_contact_ = -1;
}

Eigen::Vector2d WalkingController::modelOffset() const {
  const Cycle& c = cycle_;
  auto offset = [&](int i) -> Eigen::Vector2d {
    return (model_contacts_[i].translation() - estimated_contacts_[i].translation()).head<2>();
  };
  return c.rho * offset(c.left_contact) + (1.0 - c.rho) * offset(c.right_contact);
}

// The landing awaited in this single support: a landing not detected by the end of its single
// support is re-anchored on its last single-support measurement when the next phase begins.
void WalkingController::trackLanding() {
  const Cycle& c = cycle_;
  const bool awaited_here = c.single_support && c.phase.swing_to_contact == landing_contact_;
  if (landing_contact_ >= 0 && !awaited_here) reanchorLanding(landing_contact_, landing_measured_xy_, landing_model_xy_);
  if (c.single_support && !c.early_contact && !landed_[c.phase.swing_to_contact] &&
      landing_contact_ != c.phase.swing_to_contact) {
    landing_contact_ = c.phase.swing_to_contact;
    landing_foot_ = c.phase.swing_foot;
    landing_measured_xy_ = landing_model_xy_ = plannedPose(landing_contact_).translation().head<2>();
  }
}

// DCM observer, on the contacts in use at their estimated poses (a swinging foot keeps its
// takeoff pose until its touchdown, then takes its landing pose). The imu frame's yaw is the
// contacts' mean heading or, with observer_yaw_from_model, the IK model's (controller-facts: "the
// controller's yaw"): the torso turns against the feet while walking, and the mean heading then
// turns the estimated stance-to-swing foot vector (up to 2.5 cm at a landing, ideal plant).
void WalkingController::observe(const ControllerInput& input) {
  Cycle& c = cycle_;
  trackLanding();
  const int swing_contact = c.early_contact ? c.phase.swing_to_contact : c.phase.swing_from_contact;
  c.left_contact = c.phase.left_contact >= 0 ? c.phase.left_contact : swing_contact;
  c.right_contact = c.phase.right_contact >= 0 ? c.phase.right_contact : swing_contact;
  c.X_W_left = &estimatedPose(c.left_contact);
  c.X_W_right = &estimatedPose(c.right_contact);
  const auto start = Clock::now();
  observer_input_.joints_rad = input.joint_positions_rad;
  observer_input_.imu_orientation_W = input.imu_orientation_W;
  observer_input_.imu_angular_velocity_rad_s = input.imu_angular_velocity;
  observer_input_.imu_linear_acceleration_m_s2 = input.imu_linear_acceleration;
  observer_input_.expected_acceleration_W = c.comdd_ref;
  observer_input_.reference_yaw_rad = config_.walking.observer_yaw_from_model
                                          ? yawOf(framePose(model_, ik_.kinematics(), imu_frame_).linear())
                                          : meanContactYaw(*c.X_W_left, *c.X_W_right);
  observer_input_.left_wrench_sensor = input.left_ankle_wrench;
  observer_input_.right_wrench_sensor = input.right_ankle_wrench;
  observer_input_.left_contact_W = *c.X_W_left;
  observer_input_.right_contact_W = *c.X_W_right;
  observer_input_.pressure_ratio = c.rho;
  observer_input_.com_height_m = gait_.plan.com_height_m;
  observer_input_.zmp_height_W_m = c.surface_z;
  c.measured = &observer_.update(observer_input_, dt_);
  diag_.observer_us = microseconds(start);
  c.zmp_valid = c.measured->zmp_status == ZmpStatus::kValid;
  if (landing_contact_ >= 0) {
    const FootWrenchEstimate& foot = landing_foot_ == Foot::kLeft ? c.measured->left : c.measured->right;
    landing_measured_xy_ = foot.X_W_sole.translation().head<2>();
    landing_model_xy_ =
        framePose(model_, ik_.kinematics(), landing_foot_ == Foot::kLeft ? left_sole_ : right_sole_).translation().head<2>();
  }
}

// Touchdown of the swing foot (TouchdownDetector): looked for from touchdown_min_progress of its
// single support on, and after it in the next double support if it came late (then only
// recorded). One detected in its single support re-anchors the landed contact on the measured sole
// and switches the rest of the single support to double-support control. Also tracks the force
// peak after each touchdown.
void WalkingController::detectTouchdown() {
  Cycle& c = cycle_;
  const TouchdownConfig& config = config_.touchdown;
  const GaitPhase& phase = c.phase;
  if (time_s_ <= peak_window_end_s_) {
    const FootWrenchEstimate& foot = peak_foot_ == Foot::kLeft ? c.measured->left : c.measured->right;
    diag_.touchdown_force_peak_n = std::max(diag_.touchdown_force_peak_n, foot.wrench_W_at_sole[5]);
  }
  if (c.single_support && pending_landing_phase_ != phase.index && touchdown_phase_index_ != phase.index) {
    pending_landing_phase_ = phase.index;
    pending_landing_foot_ = phase.swing_foot;
    pending_landing_contact_ = phase.swing_to_contact;
  }
  if (pending_landing_phase_ < 0) return;
  const bool in_its_single_support = phase.index == pending_landing_phase_;
  const FootWrenchEstimate& foot = pending_landing_foot_ == Foot::kLeft ? c.measured->left : c.measured->right;
  TouchdownInput in;
  in.single_support_progress = in_its_single_support ? (time_s_ - phase.start_s) / (phase.end_s - phase.start_s) : 1.0;
  in.sole_position_W = foot.X_W_sole.translation();
  in.target_position_W = plannedPose(pending_landing_contact_).translation();
  in.vertical_force_n = foot.wrench_W_at_sole[5];
  if (!touchdownDetected(in, config)) return;
  ++diag_.touchdowns;
  diag_.last_touchdown_time_s = time_s_;
  diag_.touchdown_force_peak_n = std::max(diag_.touchdown_force_peak_n, in.vertical_force_n);
  peak_foot_ = pending_landing_foot_;
  peak_window_end_s_ = time_s_ + config.touchdown_force_window_s;
  pending_landing_phase_ = -1;
  if (!in_its_single_support) return;
  touchdown_phase_index_ = phase.index;
  if (landing_contact_ == phase.swing_to_contact) {
    reanchorLanding(landing_contact_, landing_measured_xy_, landing_model_xy_);
  }
  if (!config.touchdown_switches_phase) return;
  c.early_contact = true;
  (phase.swing_foot == Foot::kLeft ? c.left_contact : c.right_contact) = phase.swing_to_contact;
  (phase.swing_foot == Foot::kLeft ? c.X_W_left : c.X_W_right) = &estimatedPose(phase.swing_to_contact);
}

// DCM feedback (Sec. II-B): commanded ZMP, then the net wrench of eq. (wrench-pi) about z_d.
void WalkingController::dcmFeedback() {
  Cycle& c = cycle_;
  DcmFeedbackInput feedback;
  feedback.dcm_ref_W = c.dcm_ref;
  feedback.dcm_measured_W = c.measured->dcm_W;
  feedback.zmp_ref_W = c.zmp_ref;
  feedback.zmp_measured_W = c.zmp_valid ? c.measured->zmp_W : c.zmp_ref;
  feedback.omega = omega_;
  c.zmp_cmd = runDcmFeedback(feedback, dt_, dcm_state_, config_.dcm);
  c.desired = netWrenchAt(c.zmp_ref, c.com_ref, c.zmp_cmd, omega_, model_.mass_kg);
  c.desired.tail<3>().z() += model_.mass_kg * c.comdd_ref.z();
}

// Wrench distribution (Sec. II-C).
void WalkingController::distributeWrench() {
  const Cycle& c = cycle_;
  const auto start = Clock::now();
  // Each sole's supported half-length on its contact (less than the sole's where its heel
  // overhangs a tread: makeStairPlan); the landing contact for a foot touching down early.
  const auto half_length = [&](int contact) {
    return plan_.contacts[contact >= 0 ? contact : std::max(c.phase.swing_to_contact, 0)].half_length_m;
  };
  distributor_.setHalfLengths(half_length(c.phase.left_contact), half_length(c.phase.right_contact));
  if (c.single_support && !c.early_contact) {
    distributor_.distributeSingleSupport(c.phase.support_foot, c.desired, c.zmp_ref,
                                         estimatedPose(c.phase.support_contact), distribution_);
  } else {
    distributor_.distributeDoubleSupport(c.desired, c.zmp_ref, *c.X_W_left, *c.X_W_right, c.rho, distribution_);
  }
  diag_.wrench_qp_us = microseconds(start);
}

// Foot damping (eq. foot-damping-control): the contact task's angular velocity in W.
Vector6d WalkingController::contactVelocity(Foot foot) const {
  const Cycle& c = cycle_;
  const FootWrenchTarget& target = foot == Foot::kLeft ? distribution_.left : distribution_.right;
  const FootWrenchEstimate& sensed = foot == Foot::kLeft ? c.measured->left : c.measured->right;
  const Eigen::Isometry3d& X_W_C = foot == Foot::kLeft ? *c.X_W_left : *c.X_W_right;
  const Eigen::Vector2d rates = footDampingVelocity(target.cop_C, sensed.wrench_sole, config_.admittance);
  Vector6d v = Vector6d::Zero();
  v.head<3>() = X_W_C.linear() * Eigen::Vector3d(rates.x(), rates.y(), 0.0);
  return v;
}

// Whole-body admittance on the feet (Sec. III-A, III-B): foot damping drives the contact tasks'
// angular velocities, foot force difference control their vertical velocities in double
// support; in single support the swing foot follows its trajectory. Poses are the model's: the
// swing goes from where the model holds the foot to the planned landing shifted by modelOffset(),
// i.e. to the plan as seen from the measured stance sole.
void WalkingController::footAdmittance() {
  const Cycle& c = cycle_;
  const GaitPhase& phase = c.phase;
  if (c.single_support && !c.early_contact) {
    ik_.setFootContact(phase.support_foot, modelPose(phase.support_contact), contactVelocity(phase.support_foot), true);
    if (swing_phase_index_ != phase.index) {
      Eigen::Isometry3d landing = plannedPose(phase.swing_to_contact);
      landing.translation().head<2>() += modelOffset();
      swing_ = SwingFootTrajectory(modelPose(phase.swing_from_contact), landing,
                                   phase.end_s - phase.start_s, gait_.plan.swing_height_m, gait_.swing,
                                   swingFootShape(gait_.swing, phase.swing_foot,
                                                  plan_.contacts[phase.swing_from_contact].half_length_m));
      swing_phase_index_ = phase.index;
    }
    const SwingFootState s = swing_.evaluate(time_s_ - phase.start_s);
    Vector6d v, a;
    v << s.angular_velocity_W, s.velocity_W;
    a << s.angular_acceleration_W, s.acceleration_W;
    ik_.setFootSwing(phase.swing_foot, s.pose_W, v, a);
    return;
  }
  Vector6d v_left = contactVelocity(Foot::kLeft), v_right = contactVelocity(Foot::kRight);
  FootForceDifferenceInput ffdc;
  ffdc.left_force_target_n = distribution_.left.w_W[5];
  ffdc.right_force_target_n = distribution_.right.w_W[5];
  ffdc.left_force_measured_n = c.measured->left.wrench_W_at_sole[5];
  ffdc.right_force_measured_n = c.measured->right.wrench_W_at_sole[5];
  ffdc.left_height_ref_m = c.X_W_left->translation().z();
  ffdc.right_height_ref_m = c.X_W_right->translation().z();
  ffdc.left_height_commanded_m = framePose(model_, ik_.kinematics(), left_sole_).translation().z();
  ffdc.right_height_commanded_m = framePose(model_, ik_.kinematics(), right_sole_).translation().z();
  const FootVerticalVelocities vz = footForceDifferenceVelocities(ffdc, config_.admittance);
  v_left[5] = vz.left_mps;
  v_right[5] = vz.right_mps;
  ik_.setFootContact(Foot::kLeft, modelPose(c.left_contact), v_left, false);
  ik_.setFootContact(Foot::kRight, modelPose(c.right_contact), v_right, false);
}

// CoM admittance (Sec. III-C, updateComAdmittance) on the CoM task, and the chest task.
void WalkingController::comAdmittance() {
  const Cycle& c = cycle_;
  ComAdmittanceInput in;
  in.comdd_ref_W = c.comdd_ref;
  in.zmp_measured_W = c.measured->zmp_W;
  in.zmp_qp_W = distribution_.zmp_W;
  in.zmp_measured_valid = c.zmp_valid;
  in.double_support = !c.single_support || c.early_contact;
  const ComAdmittanceTargets targets = updateComAdmittance(
      in, dt_, config_.walking.com_admittance_offset_limit_m, config_.admittance, com_admittance_);
  ComTask& com = ik_.com();
  com.target_position_W = c.com_ref + targets.position_offset_W;
  com.target_position_W.head<2>() += modelOffset();
  com.target_velocity_W = c.comd_ref + targets.velocity_offset_W;
  com.target_acceleration_W = targets.acceleration_W;
  ik_.setChestPitch(config_.walking.chest_pitch_rad);
}

// Whole-body IK: integrated commanded configuration, whose joints are the servo targets.
void WalkingController::solveIk() {
  const auto start = Clock::now();
  diag_.ik_status = ik_.solve();
  diag_.ik_us = microseconds(start);
  if (diag_.ik_status == IkStatus::kSolved) targets_rad_ = ik_.configuration().joints_rad;
}

void WalkingController::recordDiagnostics() {
  const Cycle& c = cycle_;
  diag_.dcm_ref_W = c.dcm_ref;
  diag_.dcm_measured_W = c.measured->dcm_W;
  diag_.zmp_ref_W = c.zmp_ref;
  diag_.zmp_commanded_W = c.zmp_cmd;
  diag_.zmp_qp_W = distribution_.zmp_W;
  diag_.zmp_measured_W = c.measured->zmp_W;
  diag_.zmp_measured_valid = c.zmp_valid;
  diag_.com_ref_W = c.com_ref;
  diag_.com_measured_W = c.measured->com_W;
  diag_.com_admittance_offset_W = com_admittance_.position_offset_W;
  diag_.early_contact = c.early_contact;
  diag_.left_wrench_target_W = distribution_.left.w_W;
  diag_.right_wrench_target_W = distribution_.right.w_W;
  diag_.left_wrench_measured_W = c.measured->left.wrench_W_at_sole;
  diag_.right_wrench_measured_W = c.measured->right.wrench_W_at_sole;
  diag_.wrench_status = distribution_.status;
  diag_.wrench_qp_failures = distributor_.failureCount();
  diag_.mpc_failures = mpc_.numFailedSolves();
  diag_.ik_failures = ik_.failureCount();
}

}  // namespace stairlab
