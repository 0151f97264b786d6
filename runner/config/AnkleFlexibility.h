// The compliant element below each ankle of the realistic plant: HRP robots carry rubber bushes
// between the ankle (with the force sensor above them) and the sole. Modelled as a passive
// spherical joint with a spring-damper torque on roll, pitch and yaw every physics step
// (runner/sim/AnkleBush.h); the controller's model does not know about it. The integration math
// below is engine-neutral: both engines realise the same linearly implicit law.
#pragma once

#include <string_view>

#include "stabilizer/FieldInfo.h"

namespace stairlab {

enum class AnkleIntegration {
  kAuto,      // "auto": implicit in MuJoCo, explicit in Bullet (whose implicit rows are experimental)
  kImplicit,  // "implicit": τ = −K (θ + dt θ̇⁺) − D θ̇⁺, stable at any step and stiffness
  kExplicit,  // "explicit": τ = −K θ − D θ̇ at the start of the step (the former law, ω dt < 2)
};

inline const char* toString(AnkleIntegration i) {
  return i == AnkleIntegration::kAuto ? "auto" : i == AnkleIntegration::kImplicit ? "implicit" : "explicit";
}
inline bool parse(std::string_view text, AnkleIntegration& i) {
  if (text == "auto") i = AnkleIntegration::kAuto;
  else if (text == "implicit") i = AnkleIntegration::kImplicit;
  else if (text == "explicit") i = AnkleIntegration::kExplicit;
  else return false;
  return true;
}

// What `auto` means in an engine: MuJoCo's implicit bush is exact (its implicit joint damping);
// Bullet's implicit rows are stable, but their static law holds within 3 % only at 1 kHz and the
// default stiffness (runner/sim/README.md), so Bullet keeps the explicit law by default.
inline AnkleIntegration resolvedAnkleIntegration(AnkleIntegration i, bool mujoco) {
  if (i != AnkleIntegration::kAuto) return i;
  return mujoco ? AnkleIntegration::kImplicit : AnkleIntegration::kExplicit;
}

// The damping an engine must integrate implicitly (solve with the step's velocities) so that an
// explicit spring −K θ plus that damper is the linearly implicit spring-damper over a step dt:
//   −K θ − (D + K dt) θ̇⁺ = −K (θ + dt θ̇⁺) − D θ̇⁺ = −K θ⁺ − D θ̇⁺   (θ⁺ = θ + dt θ̇⁺),
// i.e. backward Euler, unconditionally stable for any K, D ≥ 0 and inertia (its extra damping
// K dt vanishes with the step). The explicit law keeps D.
inline double implicitBushDamping_nms_rad(double stiffness_nm_rad, double damping_nms_rad, double dt_s,
                                          AnkleIntegration integration) {
  return integration == AnkleIntegration::kImplicit ? damping_nms_rad + stiffness_nm_rad * dt_s : damping_nms_rad;
}

// Stiffness and damping per axis of the sole frame (x roll, y pitch, z yaw). No published figure
// for the HRP-2/HRP-4 bushes was found; the defaults are chosen so that a standing robot's ZMP
// answers a step of the commanded CoP with the first-order delay of Kajita et al. 2010 and
// Morisawa et al. 2012 (time constant measured in tests/integration/test_realistic_plant.cpp and
// stated in runner/sim/README.md). Integrated implicitly, they are bounded by the robot, not the
// step; the explicit law needs ω dt < 2 on the foot (runner/sim/AnkleBush.h).
struct AnkleFlexibilityConfig {
  bool ankle_flexibility = true;
  AnkleIntegration ankle_integration = AnkleIntegration::kAuto;
  double ankle_roll_stiffness_nm_rad = 2000.0;
  double ankle_pitch_stiffness_nm_rad = 2000.0;
  double ankle_yaw_stiffness_nm_rad = 1000.0;
  double ankle_roll_damping_nms_rad = 2.0;
  double ankle_pitch_damping_nms_rad = 2.0;
  double ankle_yaw_damping_nms_rad = 2.0;
};

template <class V>
void visitFields(AnkleFlexibilityConfig& c, V&& v) {
  v("ankle_flexibility", c.ankle_flexibility,
    FieldInfo{"", {}, "a compliant spherical joint between each ankle and its sole (false: rigid feet)"});
  v("ankle_integration", c.ankle_integration,
    FieldInfo{"", {}, "'implicit' (backward Euler, stable at any physics rate and stiffness), 'explicit' (the former law: needs sqrt(K / I_foot) dt < 2) or 'auto' (implicit in MuJoCo, explicit in Bullet, whose implicit rows are experimental)"});
  v("ankle_roll_stiffness_nm_rad", c.ankle_roll_stiffness_nm_rad,
    FieldInfo{"N·m/rad", positive(1e7), "rotational stiffness of the ankle bush about the sole's x axis"});
  v("ankle_pitch_stiffness_nm_rad", c.ankle_pitch_stiffness_nm_rad,
    FieldInfo{"N·m/rad", positive(1e7), "rotational stiffness of the ankle bush about the sole's y axis"});
  v("ankle_yaw_stiffness_nm_rad", c.ankle_yaw_stiffness_nm_rad,
    FieldInfo{"N·m/rad", positive(1e7), "rotational stiffness of the ankle bush about the sole's z axis"});
  v("ankle_roll_damping_nms_rad", c.ankle_roll_damping_nms_rad,
    FieldInfo{"N·m·s/rad", nonNegative(1e6), "rotational damping of the ankle bush about the sole's x axis"});
  v("ankle_pitch_damping_nms_rad", c.ankle_pitch_damping_nms_rad,
    FieldInfo{"N·m·s/rad", nonNegative(1e6), "rotational damping of the ankle bush about the sole's y axis"});
  v("ankle_yaw_damping_nms_rad", c.ankle_yaw_damping_nms_rad,
    FieldInfo{"N·m·s/rad", nonNegative(1e6), "rotational damping of the ankle bush about the sole's z axis"});
}

}  // namespace stairlab
