// The metrics of one closed-loop run and their field list: the single description that
// `stairlab run` (JSON and text), the results database and the README's metric table read.
#pragma once

#include <string>
#include <type_traits>
#include <vector>

#include "runner/common/Json.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

struct ClosedLoopMetrics {
  int fell = 0;
  double fall_time_s = 0.0;
  std::string fall_reason;
  int steps_planned = 0;
  int steps_completed = 0;
  double climb_time_s = 0.0;
  double touchdown_force_peak_n = 0.0;
  int feet_on_final_contacts = 0;
  double landing_error_max_m = 0.0;
  double landing_drift_max_m = 0.0;
  double plan_duration_s = 0.0;
  double push_time_s = 0.0;
  double push_impulse_applied_ns = 0.0;
  double dcm_error_rms_m = 0.0;
  double dcm_error_max_m = 0.0;
  double zmp_error_rms_m = 0.0;
  double zmp_error_max_m = 0.0;
  double zmp_offset_rms_m = 0.0;
  double dcm_error_rms_walking_m = 0.0;
  double zmp_error_rms_walking_m = 0.0;
  double dcm_error_hf_rms_m = 0.0;
  double dcm_error_peak_hz = 0.0;
  double com_error_rms_m = 0.0;
  double foot_slip_max_m = 0.0;
  double base_tilt_max_rad = 0.0;
  double max_knee_torque_nm = 0.0;
  double max_knee_velocity_rad_s = 0.0;
  double knee_velocity_limit_rad_s = 0.0;
  double peak_mech_power_w = 0.0;
  double min_shank_clearance_m = 0.0;
  double min_shank_clearance_time_s = 0.0;
  int min_shank_clearance_tread = 0;
  double min_swing_shank_clearance_m = 0.0;
  int qp_failures = 0;
  int mpc_failures = 0;
  int ik_failures = 0;
  double ctrl_cycle_median_ms = 0.0;
  double ctrl_cycle_p99_ms = 0.0;
  double physics_step_median_ms = 0.0;
  double realtime_factor = 0.0;
  double wall_time_s = 0.0;
  double controller_share = 0.0;

  JsonObject toJson() const;
};

// Tracking metrics are over every control cycle of the run and horizontal unless said otherwise.
template <class M>
  requires std::is_same_v<std::remove_const_t<M>, ClosedLoopMetrics>
void visitFields(M& m, auto&& v) {
  v("fell", m.fell, FieldInfo{"1", interval(0, 1), "1 when the run ended in a fall (see fall_reason)"});
  v("fall_time_s", m.fall_time_s, FieldInfo{"s", nonNegative(), "time of the fall (0 without one)"});
  v("fall_reason", m.fall_reason,
    FieldInfo{"", {}, "\"\", base_low, base_tilt, body_contact:LINK@(x,y,z) or nan (see FallDetector.h)"});
  v("steps_planned", m.steps_planned, FieldInfo{"1", nonNegative(), "swings of the footstep plan"});
  v("steps_completed", m.steps_completed,
    FieldInfo{"1", nonNegative(),
              "swings whose sole ended within 3 cm of the planned contact, relative to the stance sole (truth)"});
  v("climb_time_s", m.climb_time_s,
    FieldInfo{"s", nonNegative(),
              "measured time of the last touchdown (0 if a step was missed); planned: the plan's duration minus "
              "its final double support"});
  v("touchdown_force_peak_n", m.touchdown_force_peak_n,
    FieldInfo{"N", nonNegative(), "largest sensed vertical force of a landing foot within 0.1 s after its touchdown"});
  v("feet_on_final_contacts", m.feet_on_final_contacts,
    FieldInfo{"1", interval(0, 1),
              "1 when both soles end within 3 cm of the plan's last two contacts in the world (the open-loop plan's "
              "drift included, see landing_drift_max_m)"});
  v("landing_error_max_m", m.landing_error_max_m,
    FieldInfo{"m", nonNegative(),
              "largest 3-D miss of a swing sole at the end of its single support, relative to the stance sole: "
              "(p_swing − p_stance) − (c_swing − c_stance), truth against plan"});
  v("landing_drift_max_m", m.landing_drift_max_m,
    FieldInfo{"m", nonNegative(),
              "largest 3-D distance of a swing sole from its planned contact in the world at the end of its single "
              "support (truth): the drift the open-loop plan accumulates"});
  v("plan_duration_s", m.plan_duration_s, FieldInfo{"s", nonNegative(), "duration of the footstep plan"});
  v("push_time_s", m.push_time_s,
    FieldInfo{"s", nonNegative(), "start of the gait-placed push (simulation.plant.push_*) resolved on the plan (0 without one)"});
  v("push_impulse_applied_ns", m.push_impulse_applied_ns,
    FieldInfo{"N·s", nonNegative(),
              "impulse of the gait-placed push the run applied: its force x the physics steps it covered x the step "
              "(less than push_impulse_ns after an earlier fall; 0 without one)"});
  v("dcm_error_rms_m", m.dcm_error_rms_m, FieldInfo{"m", nonNegative(), "RMS of ‖ξ_d − ξ_m‖ (pattern vs observer DCM)"});
  v("dcm_error_max_m", m.dcm_error_max_m, FieldInfo{"m", nonNegative(), "max of ‖ξ_d − ξ_m‖"});
  v("zmp_error_rms_m", m.zmp_error_rms_m,
    FieldInfo{"m", nonNegative(), "RMS of ‖z_m − z_qp‖ (measured vs distributed ZMP), cycles with a valid z_m"});
  v("zmp_error_max_m", m.zmp_error_max_m, FieldInfo{"m", nonNegative(), "max of ‖z_m − z_qp‖, cycles with a valid z_m"});
  v("zmp_offset_rms_m", m.zmp_offset_rms_m, FieldInfo{"m", nonNegative(), "RMS of ‖z_qp − z_d‖ (distributed vs pattern ZMP)"});
  v("dcm_error_rms_walking_m", m.dcm_error_rms_walking_m,
    FieldInfo{"m", nonNegative(), "RMS of ‖ξ_d − ξ_m‖ from the first swing to the last detected touchdown (0: none)"});
  v("zmp_error_rms_walking_m", m.zmp_error_rms_walking_m,
    FieldInfo{"m", nonNegative(), "RMS of ‖z_m − z_qp‖ from the first swing to the last detected touchdown (0: none)"});
  v("dcm_error_hf_rms_m", m.dcm_error_hf_rms_m,
    FieldInfo{"m", nonNegative(),
              "RMS of ‖h‖ from the first swing to the last detected touchdown (dcm_error_rms_walking_m's part), "
              "h = (ξ_d − ξ_m).xy minus its centred moving average of 2·round(0.25 s/dt)+1 samples per axis (0.505 s "
              "at dt 5 ms, shortened at the part's ends): the DCM error above ~2 Hz (stabilizer/DcmOscillation.h). "
              "scripts/phenomena_trace.py osc builds the same h from the first single support to the trace's end "
              "and prints its x and y RMS: over one stretch this is their root sum of squares. 0 when the part is "
              "shorter than 1 s"});
  v("dcm_error_peak_hz", m.dcm_error_peak_hz,
    FieldInfo{"Hz", nonNegative(25),
              "frequency of the largest peak within 1–25 Hz of the power spectrum of dcm_error_hf_rms_m's h (each "
              "axis minus its mean, Hann window, DFT every 0.05 Hz, power summed over x and y; a peak is at least "
              "both grid neighbours): a lone tone to within 0.025 Hz, two tones closer than ~2/T (T the part's "
              "duration) seen as one. osc's peak is of the error itself, per axis, unwindowed, every 1/T. 0 when the "
              "part is shorter than 1 s or has no peak"});
  v("com_error_rms_m", m.com_error_rms_m, FieldInfo{"m", nonNegative(), "RMS of ‖c_d − c_m‖ in 3-D"});
  v("foot_slip_max_m", m.foot_slip_max_m,
    FieldInfo{"m", nonNegative(), "largest horizontal drift of a sole during one contact, from 0.1 s after it began (truth)"});
  v("base_tilt_max_rad", m.base_tilt_max_rad,
    FieldInfo{"rad", interval(0, 3.1416),
              "largest tilt of the root link from vertical (truth, roll and pitch together): the lean; the fall detector "
              "stops a run at 0.5"});
  v("max_knee_torque_nm", m.max_knee_torque_nm, FieldInfo{"N·m", nonNegative(), "largest absolute knee motor torque"});
  v("max_knee_velocity_rad_s", m.max_knee_velocity_rad_s,
    FieldInfo{"rad/s", nonNegative(), "largest absolute knee joint velocity (L_KNEE_P, R_KNEE_P; the engine's, no noise) over the run"});
  v("knee_velocity_limit_rad_s", m.knee_velocity_limit_rad_s,
    FieldInfo{"rad/s", nonNegative(), "the smaller of the two knees' URDF velocity limits, for max_knee_velocity_rad_s (0 when the URDF gives none)"});
  v("peak_mech_power_w", m.peak_mech_power_w, FieldInfo{"W", nonNegative(), "max over time of Σ_j max(τ_j q̇_j, 0)"});
  v("min_shank_clearance_m", m.min_shank_clearance_m,
    FieldInfo{"m", interval(-1.0, 100.0),
              "smallest distance of either shank's collision shapes (knee link, URDF) from the staircase's blocks over "
              "the run (truth; -radius in contact; runner/sim/ShankClearance.h)"});
  v("min_shank_clearance_time_s", m.min_shank_clearance_time_s,
    FieldInfo{"s", nonNegative(), "when min_shank_clearance_m was reached"});
  v("min_shank_clearance_tread", m.min_shank_clearance_tread,
    FieldInfo{"1", nonNegative(), "the block min_shank_clearance_m was measured to: 0 the ground, k the block under tread k"});
  v("min_swing_shank_clearance_m", m.min_swing_shank_clearance_m,
    FieldInfo{"m", interval(-1.0, 100.0),
              "the same for the swinging leg's shank in single supports only (min_shank_clearance_m below it: the stance "
              "shank came closer)"});
  v("qp_failures", m.qp_failures, FieldInfo{"1", nonNegative(), "wrench distribution QP failures (each falls back)"});
  v("mpc_failures", m.mpc_failures, FieldInfo{"1", nonNegative(), "MPC solve failures (each falls back)"});
  v("ik_failures", m.ik_failures, FieldInfo{"1", nonNegative(), "whole-body IK failures (each falls back)"});
  v("ctrl_cycle_median_ms", m.ctrl_cycle_median_ms,
    FieldInfo{"ms", nonNegative(), "median wall time of a controller step", kWallClock});
  v("ctrl_cycle_p99_ms", m.ctrl_cycle_p99_ms,
    FieldInfo{"ms", nonNegative(), "99th percentile of the controller step's wall time", kWallClock});
  v("physics_step_median_ms", m.physics_step_median_ms,
    FieldInfo{"ms", nonNegative(), "median wall time of one physics step (either engine)", kWallClock});
  v("realtime_factor", m.realtime_factor, FieldInfo{"1", nonNegative(), "simulated time / wall time", kWallClock});
  v("wall_time_s", m.wall_time_s, FieldInfo{"s", nonNegative(), "wall time of the run (set-up included)", kWallClock});
  v("controller_share", m.controller_share,
    FieldInfo{"1", nonNegative(), "controller wall time / wall_time_s", kWallClock});
}

// Metrics whose values measure the machine, not the simulation (never bit-identical): the fields
// marked kWallClock, in field-list order. The one reader of that flag.
const std::vector<std::string>& timingMetrics();
bool isTimingMetric(const std::string& key);

}  // namespace stairlab
