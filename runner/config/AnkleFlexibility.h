// The compliant element below each ankle of the realistic plant: HRP robots carry rubber bushes
// between the ankle (with the force sensor above them) and the sole. Modelled as a passive
// spherical joint with a spring-damper torque on roll, pitch and yaw every physics step
// (runner/sim/AnkleBush.h); the controller's model does not know about it.
#pragma once

#include "stabilizer/FieldInfo.h"

namespace stairlab {

// Stiffness and damping per axis of the sole frame (x roll, y pitch, z yaw). No published figure
// for the HRP-2/HRP-4 bushes was found; the defaults are chosen so that a standing robot's ZMP
// answers a step of the commanded CoP with the first-order delay of Kajita et al. 2010 and
// Morisawa et al. 2012 (time constant measured in tests/integration/test_realistic_plant.cpp and
// stated in runner/sim/README.md). Explicit torques bound them (runner/sim/AnkleBush.h).
struct AnkleFlexibilityConfig {
  bool ankle_flexibility = true;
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
