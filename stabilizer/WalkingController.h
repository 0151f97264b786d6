// The walking controller: each control period, the walking pattern (the paper's LIPM MPC, or with
// gait.pattern=dcm_vrp the 3-D DCM plan of VrpDcmPlan.h), the stabilizer and the whole-body IK.
// Encoders, IMU and two ankle wrenches in, joint position targets out; in the order of Fig. 2:
// pattern, DCM observer, touchdown detection, DCM feedback, wrench distribution, whole-body
// admittance (foot damping, foot force difference control, CoM admittance), IK. The plan's
// timing is fixed: a touchdown detected before the end of a single support switches the rest of
// it to double-support control (as the paper's code does); the MPC and the phases do not shift.
// A plan without steps (makeStandPlan) is a stand: the MPC is fed the soles' midpoint as a constant
// ZMP reference and, from rest with the CoM above that midpoint (the closed loop's start), its
// pattern stays there, so z_d and xi_d are constant.
// With walking.reanchor_landings, a landed contact takes the horizontal sole position the
// observer measured at its touchdown (relative to the stance sole), so the observer, the wrench
// distribution and the next swing target see where the foot is, not where the plan put it, and a
// measured landing error is corrected by the next step instead of inherited. The IK's model keeps
// its own frame, offset from the estimate by what the model's soles and the measured ones differ. No
// globals: many controllers run side by side; nothing is allocated per cycle after construction.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "stabilizer/ComHeightPlan.h"
#include "stabilizer/DcmObserver.h"
#include "stabilizer/FieldInfo.h"
#include "stabilizer/FootstepPlan.h"
#include "stabilizer/StabilizerConfig.h"
#include "stabilizer/SwingFootTrajectory.h"
#include "stabilizer/TouchdownDetector.h"
#include "stabilizer/VrpDcmPlan.h"
#include "stabilizer/WholeBodyIk.h"

namespace stairlab {

// What the robot's sensors report (see runner/sim/SimWorld.h for the conventions).
struct ControllerInput {
  Eigen::VectorXd joint_positions_rad;                                    // model joint order
  Eigen::Quaterniond imu_orientation_W = Eigen::Quaterniond::Identity();  // IMU frame in W
  Eigen::Vector3d imu_angular_velocity = Eigen::Vector3d::Zero();         // gyro, rad/s, IMU frame
  Eigen::Vector3d imu_linear_acceleration = Eigen::Vector3d::Zero();      // specific force, m/s^2, IMU frame
  Wrench6d left_ankle_wrench = Wrench6d::Zero();   // ground on foot, at the sensor frame
  Wrench6d right_ankle_wrench = Wrench6d::Zero();
};

// Everything worth plotting or measuring, refreshed every step (W frame, SI units).
struct ControllerDiagnostics {
  double time_s = 0.0;
  PhaseKind phase = PhaseKind::kInitialDoubleSupport;
  int step = 0;                  // footstep plan step (see GaitPhase::step)
  double pressure_ratio = 0.5;   // rho, the left foot's share of the load
  Eigen::Vector3d dcm_ref_W = Eigen::Vector3d::Zero();       // xi_d
  Eigen::Vector3d dcm_measured_W = Eigen::Vector3d::Zero();  // xi_m
  Eigen::Vector3d zmp_ref_W = Eigen::Vector3d::Zero();       // z_d (pattern)
  Eigen::Vector3d zmp_commanded_W = Eigen::Vector3d::Zero(); // z (DCM feedback)
  Eigen::Vector3d zmp_qp_W = Eigen::Vector3d::Zero();        // z_qp (distributed)
  Eigen::Vector3d zmp_measured_W = Eigen::Vector3d::Zero();  // z_m (ankle sensors)
  bool zmp_measured_valid = false;
  Eigen::Vector3d com_ref_W = Eigen::Vector3d::Zero();       // c_d
  Eigen::Vector3d com_measured_W = Eigen::Vector3d::Zero();  // c_m
  Eigen::Vector3d com_admittance_offset_W = Eigen::Vector3d::Zero();
  Wrench6d left_wrench_target_W = Wrench6d::Zero();   // about each sole centre, W axes
  Wrench6d right_wrench_target_W = Wrench6d::Zero();
  Wrench6d left_wrench_measured_W = Wrench6d::Zero();
  Wrench6d right_wrench_measured_W = Wrench6d::Zero();
  WrenchDistributionStatus wrench_status = WrenchDistributionStatus::kSolved;
  QpStatus mpc_status = QpStatus::kSolved;
  IkStatus ik_status = IkStatus::kSolved;
  int wrench_qp_failures = 0;
  int mpc_failures = 0;
  int ik_failures = 0;
  bool mpc_solved_this_cycle = false;
  double mpc_solve_us = 0.0;   // 0 when not solved this cycle
  double wrench_qp_us = 0.0;
  double ik_us = 0.0;
  // Touchdown (TouchdownDetector): whether the current single support has detected its landing
  // and runs double-support control since; touchdowns detected since reset, the controller time of
  // the last one, and the largest sensed vertical force of a landing foot within
  // touchdown_force_window_s of its touchdown.
  bool early_contact = false;
  int touchdowns = 0;
  double last_touchdown_time_s = 0.0;
  double touchdown_force_peak_n = 0.0;
  double observer_us = 0.0;
  double cycle_us = 0.0;       // whole step()
};

// The diagnostics' field list, one entry per member (`stairlab outputs` and the README list it; a
// test checks that it covers the whole struct). Vectors and wrenches are in W.
template <class D>
  requires std::is_same_v<std::remove_const_t<D>, ControllerDiagnostics>
void visitFields(D& d, auto&& v) {
  v("time_s", d.time_s, FieldInfo{"s", nonNegative(), "controller time since reset()"});
  v("phase", d.phase, FieldInfo{"", {}, "gait phase (PhaseKind)"});
  v("step", d.step, FieldInfo{"1", nonNegative(), "footstep plan step (GaitPhase::step)"});
  v("pressure_ratio", d.pressure_ratio, FieldInfo{"1", interval(0, 1), "ρ, the left foot's share of the load"});
  v("dcm_ref_W", d.dcm_ref_W, FieldInfo{"m", {}, "pattern DCM ξ_d"});
  v("dcm_measured_W", d.dcm_measured_W, FieldInfo{"m", {}, "observer DCM ξ_m"});
  v("zmp_ref_W", d.zmp_ref_W, FieldInfo{"m", {}, "pattern ZMP z_d"});
  v("zmp_commanded_W", d.zmp_commanded_W, FieldInfo{"m", {}, "commanded ZMP z of the DCM feedback (eq. 8)"});
  v("zmp_qp_W", d.zmp_qp_W, FieldInfo{"m", {}, "ZMP of the distributed wrenches z_qp"});
  v("zmp_measured_W", d.zmp_measured_W, FieldInfo{"m", {}, "measured ZMP z_m (ankle sensors)"});
  v("zmp_measured_valid", d.zmp_measured_valid, FieldInfo{"1", interval(0, 1), "z_m is defined (enough vertical force)"});
  v("com_ref_W", d.com_ref_W, FieldInfo{"m", {}, "CoM task target c_d"});
  v("com_measured_W", d.com_measured_W, FieldInfo{"m", {}, "measured CoM c_m"});
  v("com_admittance_offset_W", d.com_admittance_offset_W, FieldInfo{"m", {}, "CoM admittance shift of the CoM target"});
  v("left_wrench_target_W", d.left_wrench_target_W, FieldInfo{"N·m, N", {}, "left foot wrench from the QP, about the sole centre"});
  v("right_wrench_target_W", d.right_wrench_target_W, FieldInfo{"N·m, N", {}, "right foot wrench from the QP, about the sole centre"});
  v("left_wrench_measured_W", d.left_wrench_measured_W, FieldInfo{"N·m, N", {}, "left ankle sensor wrench, about the sole centre"});
  v("right_wrench_measured_W", d.right_wrench_measured_W, FieldInfo{"N·m, N", {}, "right ankle sensor wrench, about the sole centre"});
  v("wrench_status", d.wrench_status, FieldInfo{"", {}, "status of this cycle's wrench distribution"});
  v("mpc_status", d.mpc_status, FieldInfo{"", {}, "status of the last MPC solve"});
  v("ik_status", d.ik_status, FieldInfo{"", {}, "status of this cycle's IK"});
  v("wrench_qp_failures", d.wrench_qp_failures, FieldInfo{"1", nonNegative(), "wrench QP failures since reset()"});
  v("mpc_failures", d.mpc_failures, FieldInfo{"1", nonNegative(), "MPC failures since reset()"});
  v("ik_failures", d.ik_failures, FieldInfo{"1", nonNegative(), "IK failures since reset()"});
  v("mpc_solved_this_cycle", d.mpc_solved_this_cycle, FieldInfo{"1", interval(0, 1), "the MPC was solved in this cycle"});
  v("mpc_solve_us", d.mpc_solve_us, FieldInfo{"µs", nonNegative(), "MPC solve wall time (0 when not solved)"});
  v("wrench_qp_us", d.wrench_qp_us, FieldInfo{"µs", nonNegative(), "wrench distribution wall time"});
  v("ik_us", d.ik_us, FieldInfo{"µs", nonNegative(), "whole-body IK wall time"});
  v("early_contact", d.early_contact,
    FieldInfo{"1", interval(0, 1), "this single support detected its touchdown and runs double-support control"});
  v("touchdowns", d.touchdowns, FieldInfo{"1", nonNegative(), "touchdowns detected since reset()"});
  v("last_touchdown_time_s", d.last_touchdown_time_s, FieldInfo{"s", nonNegative(), "controller time of the last touchdown"});
  v("touchdown_force_peak_n", d.touchdown_force_peak_n,
    FieldInfo{"N", nonNegative(), "largest sensed vertical force of a landing foot within the window after its touchdown"});
  v("observer_us", d.observer_us, FieldInfo{"µs", nonNegative(), "DCM observer wall time"});
  v("cycle_us", d.cycle_us, FieldInfo{"µs", nonNegative(), "wall time of the whole step()"});
}

class WalkingController {
 public:
  // `model` and `plan` must outlive the controller. `half_sitting` is the posture task's target.
  WalkingController(const RobotModel& model, const FootstepPlan& plan, const Eigen::VectorXd& half_sitting,
                    const GaitSection& gait, const StabilizerConfig& config, double control_period_s);

  // Starts the plan at time 0 with the robot known to be at rest in configuration q.
  void reset(const Configuration& q);
  // The gyro offsets the robot measured standing still before the run [rad/s, IMU frame]: the DCM
  // observer's attitude filter starts its bias estimate from them at every reset().
  void setCalibratedGyroBias(const Eigen::Vector3d& gyro_bias_rad_s) { observer_.setCalibratedGyroBias(gyro_bias_rad_s); }
  // One control period: returns the joint position targets (model joint order).
  const Eigen::VectorXd& step(const ControllerInput& input);

  const ControllerDiagnostics& diagnostics() const { return diag_; }
  double time() const { return time_s_; }
  double controlPeriod() const { return dt_; }
  bool planFinished() const { return time_s_ >= plan_.duration_s(); }
  const WholeBodyIk& ik() const { return ik_; }
  const DcmObserverState& observer() const { return observer_.state(); }

 private:
  struct ZmpReference {
    Eigen::Vector3d zmp_W;
    SupportPolygon support;
  };
  // What one cycle's stages hand each other; refreshed by every step(). Who writes and who reads
  // each field, in the stages' order (trackLanding runs inside observe):
  //   field                                writer                          readers
  //   phase, rho, single_support           beginCycle                      observe, detectTouchdown, distributeWrench,
  //                                                                        footAdmittance, comAdmittance
  //   early_contact                        beginCycle, detectTouchdown     observe, distributeWrench, footAdmittance,
  //                                                                        comAdmittance, recordDiagnostics
  //   com_ref, comd_ref, comdd_ref         updatePattern                   observe (comdd), dcmFeedback, comAdmittance,
  //                                                                        recordDiagnostics (com)
  //   zmp_ref, dcm_ref, surface_z          updatePattern                   observe (surface_z), dcmFeedback,
  //                                                                        distributeWrench (zmp), recordDiagnostics
  //   left_contact, right_contact,         observe                         detectTouchdown, distributeWrench (poses),
  //   X_W_left, X_W_right                                                  footAdmittance
  //   measured, zmp_valid                  observe                         detectTouchdown, dcmFeedback, footAdmittance,
  //                                                                        comAdmittance, recordDiagnostics
  //   zmp_cmd, desired                     dcmFeedback                     distributeWrench (desired), recordDiagnostics
  // solveIk reads the tasks the admittance stages set on ik_, not the cycle.
  struct Cycle {
    GaitPhase phase;
    double rho = 0.5;
    bool single_support = false;
    bool early_contact = false;  // single support whose landing was detected: double-support control
    Eigen::Vector3d com_ref = Eigen::Vector3d::Zero(), comd_ref = Eigen::Vector3d::Zero(),
                    comdd_ref = Eigen::Vector3d::Zero();
    Eigen::Vector3d zmp_ref = Eigen::Vector3d::Zero(), dcm_ref = Eigen::Vector3d::Zero();
    double surface_z = 0.0;                          // height of the ZMP plane in W
    int left_contact = -1, right_contact = -1;        // contacts in use
    const Eigen::Isometry3d* X_W_left = nullptr;     // their estimated poses (plan until landed)
    const Eigen::Isometry3d* X_W_right = nullptr;
    const DcmObserverState* measured = nullptr;
    bool zmp_valid = false;
    Eigen::Vector3d zmp_cmd = Eigen::Vector3d::Zero();
    Wrench desired = Wrench::Zero();                 // net wrench of eq. (wrench-pi)
  };

  ZmpReference zmpReferenceAt(double t_s) const;
  void solvePattern();
  // The stages of step(), in the order it calls them.
  void beginCycle();
  void updatePattern();
  void observe(const ControllerInput& input);
  void detectTouchdown();
  void dcmFeedback();
  void distributeWrench();
  void footAdmittance();
  void comAdmittance();
  void solveIk();
  void recordDiagnostics();
  Vector6d contactVelocity(Foot foot) const;
  const Eigen::Isometry3d& plannedPose(int contact) const { return plan_.contacts[contact].pose_W; }
  // Where the observer believes a contact's sole is (W) and where the IK's model holds it: the
  // planned pose, with the horizontal position measured at its landing once it landed.
  const Eigen::Isometry3d& estimatedPose(int contact) const { return estimated_contacts_[contact]; }
  const Eigen::Isometry3d& modelPose(int contact) const { return model_contacts_[contact]; }
  // Records a landing: the sole's horizontal position as measured (W) and in the IK's model.
  void reanchorLanding(int contact, const Eigen::Vector2d& measured_xy, const Eigen::Vector2d& model_xy);
  // Horizontal offset [m] of the IK's model frame from the estimate: model minus estimated
  // position of the contacts in use, weighted by rho like the observer's anchor.
  Eigen::Vector2d modelOffset() const;
  void trackLanding();

  const RobotModel& model_;
  const FootstepPlan& plan_;
  GaitSection gait_;
  StabilizerConfig config_;
  double dt_;
  double omega_;
  int left_sole_, right_sole_, imu_frame_;

  ModelPredictiveControl mpc_;
  MpcPreview preview_;
  double next_mpc_time_s_ = 0.0;
  DcmObserver observer_;
  DcmObserverInput observer_input_;
  DcmFeedbackState dcm_state_;
  WrenchDistributor distributor_;
  WrenchDistributionResult distribution_;
  WholeBodyIk ik_;
  SwingFootTrajectory swing_;
  int swing_phase_index_ = -1;
  ComHeightPlan com_height_;
  // gait.pattern dcm_vrp: the 3-D DCM plan replaces the MPC and the CoM height plan (empty otherwise).
  bool vrp_pattern_ = false;
  VrpDcmPlan vrp_plan_;

  ComAdmittanceState com_admittance_;
  // Touchdown: the single support whose landing is awaited (-1: none), its foot and contact; the
  // single support whose landing was detected in it; the end of the force-peak window.
  int pending_landing_phase_ = -1;
  Foot pending_landing_foot_ = Foot::kLeft;
  int pending_landing_contact_ = -1;
  int touchdown_phase_index_ = -1;
  Foot peak_foot_ = Foot::kLeft;
  double peak_window_end_s_ = -1.0;
  // Landing re-anchoring: estimated and model poses per contact; the contact whose landing is
  // awaited (-1: none) and the last single-support measurement of its sole (W and model).
  std::vector<Eigen::Isometry3d> estimated_contacts_, model_contacts_;
  std::vector<char> landed_;
  int landing_contact_ = -1;
  Foot landing_foot_ = Foot::kLeft;
  Eigen::Vector2d landing_measured_xy_ = Eigen::Vector2d::Zero(), landing_model_xy_ = Eigen::Vector2d::Zero();
  double time_s_ = 0.0;
  Eigen::VectorXd targets_rad_;
  Cycle cycle_;
  ControllerDiagnostics diag_;
};

}  // namespace stairlab
