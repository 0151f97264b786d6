// The realistic plant's joint servos, in continuous time so that the servo is the same at every
// physics rate (the ideal plant's servo is a fraction per step), torques bounded by the URDF effort
// limits, targets one control period late. Two laws: `pd` (default), a torque-level PD with finite
// stiffness K = effort / pd_saturation_error_rad and damping D = K pd_damping_time_s per joint;
// `velocity`, a position loop around a velocity loop (a velocity source, infinitely stiff up to
// the effort limit). The PD math below is engine-neutral: any simulator maps joint state and
// target to a torque with it.
#pragma once

#include <algorithm>
#include <cmath>
#include <string_view>

#include "stabilizer/FieldInfo.h"

namespace stairlab {

enum class ServoLaw {
  kTorquePd,  // "pd": τ = K (q* − q) − D q̇, finite stiffness
  kVelocity,  // "velocity": v̇ = ω_v (K_p (q* − q) − v), a velocity source
};

inline const char* toString(ServoLaw law) { return law == ServoLaw::kTorquePd ? "pd" : "velocity"; }
inline bool parse(std::string_view text, ServoLaw& law) {
  if (text == "pd") law = ServoLaw::kTorquePd;
  else if (text == "velocity") law = ServoLaw::kVelocity;
  else return false;
  return true;
}

struct ServoModelConfig {
  ServoLaw servo_law = ServoLaw::kTorquePd;
  double pd_saturation_error_rad = 0.02;           // rad: position error at which K (q* − q) reaches the effort limit
  double pd_damping_time_s = 0.003;                // s: D / K of every joint
  double servo_position_gain_1_s = 100.0;          // 1/s: joint velocity commanded per rad of position error
  double servo_velocity_bandwidth_1_s = 1000.0;    // 1/s: first-order lag of the velocity loop
  double command_latency_s = 0.005;                // s: targets reach the servos one control period late
};

template <class V>
void visitFields(ServoModelConfig& c, V&& v) {
  v("servo_law", c.servo_law,
    FieldInfo{"", {}, "'pd' (torque-level PD, finite stiffness) or 'velocity' (position loop over a velocity loop)"});
  v("pd_saturation_error_rad", c.pd_saturation_error_rad,
    FieldInfo{"rad", positive(1.0), "pd law: position error at which the spring torque reaches the URDF effort limit (K = effort / this)"});
  v("pd_damping_time_s", c.pd_damping_time_s,
    FieldInfo{"s", nonNegative(1.0), "pd law: damping over stiffness D / K of every joint"});
  v("servo_position_gain_1_s", c.servo_position_gain_1_s,
    FieldInfo{"1/s", positive(1e4), "position-loop gain: commanded joint velocity per rad of position error"});
  v("servo_velocity_bandwidth_1_s", c.servo_velocity_bandwidth_1_s,
    FieldInfo{"1/s", positive(1e5), "bandwidth of the velocity loop (first-order lag of the joint velocity)"});
  v("command_latency_s", c.command_latency_s,
    FieldInfo{"s", nonNegative(0.1), "delay between the controller's targets and the servos (whole physics steps)"});
}

// Per-step gains of Bullet's joint motor (target velocity v⁺ = v + kp (q* − q) / dt + kd (0 − v))
// that realise v̇ = ω_v (K_p (q* − q) − v) exactly over a step dt for a frozen position error:
//   kd = 1 − exp(−ω_v dt),  kp = kd K_p dt.
struct MotorStepGains {
  double kp = 0.0;
  double kd = 0.0;
};

inline MotorStepGains motorStepGains(const ServoModelConfig& c, double dt_s) {
  const double kd = 1.0 - std::exp(-c.servo_velocity_bandwidth_1_s * dt_s);
  return {kd * c.servo_position_gain_1_s * dt_s, kd};
}

// One joint's PD servo: stiffness K [N m/rad], damping D [N m s/rad], torque bound [N m].
struct PdServoGains {
  double stiffness_nm_rad = 0.0;
  double damping_nms_rad = 0.0;
  double effort_limit_nm = 0.0;
};

inline PdServoGains pdServoGains(const ServoModelConfig& c, double effort_limit_nm) {
  const double k = effort_limit_nm / c.pd_saturation_error_rad;
  return {k, k * c.pd_damping_time_s, effort_limit_nm};
}

// The PD torque at a state, clamped to the effort limit: τ = sat(K (q* − q) + D (q̇* − q̇)).
inline double pdServoTorque(const PdServoGains& g, double q_rad, double v_rad_s, double target_rad,
                            double target_velocity_rad_s = 0.0) {
  const double tau = g.stiffness_nm_rad * (target_rad - q_rad) + g.damping_nms_rad * (target_velocity_rad_s - v_rad_s);
  return std::clamp(tau, -g.effort_limit_nm, g.effort_limit_nm);
}

// The same law integrated implicitly over a step dt (backward Euler, stable for any stiffness and
// joint inertia): the torque is evaluated at the end-of-step state, τ = K (q* − q − dt q̇⁺) − D q̇⁺.
// Solved for q̇⁺ it is a soft velocity constraint on the joint, with λ = τ dt its impulse:
//   q̇⁺ = v_target − compliance λ,  v_target = K (q* − q) / (K dt + D),  compliance = 1 / (dt (K dt + D)),
// which an impulse-based engine solves together with its contacts (|λ| ≤ effort dt).
struct ImplicitPdRow {
  double target_velocity_rad_s = 0.0;
  double compliance_rad_per_nms2 = 0.0;  // rad/s of velocity per N m s of impulse
};

inline ImplicitPdRow implicitPdRow(const PdServoGains& g, double q_rad, double target_rad, double dt_s) {
  const double stiffness_term = g.stiffness_nm_rad * dt_s + g.damping_nms_rad;  // N m s/rad
  return {g.stiffness_nm_rad * (target_rad - q_rad) / stiffness_term, 1.0 / (dt_s * stiffness_term)};
}

}  // namespace stairlab
