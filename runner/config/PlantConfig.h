// The simulated robot's servos and sensor noise: experiment keys under `simulation.`, kept apart
// from the Bullet world so that the experiment config does not include the simulator.
#pragma once

#include <string_view>
#include <vector>

#include "runner/config/AnkleFlexibility.h"
#include "runner/config/Push.h"
#include "runner/config/SensorModel.h"
#include "runner/config/StairPush.h"
#include "runner/config/ServoModel.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

// Standard deviations of zero-mean Gaussian noise added to sensor readings (off by default).
struct SensorNoiseConfig {
  double encoder_noise_rad = 0.0;
  double force_noise_n = 0.0;
  double torque_noise_nm = 0.0;
  double gyro_noise_rad_s = 0.0;
  double accelerometer_noise_m_s2 = 0.0;
  double imu_orientation_noise_rad = 0.0;
  unsigned noise_seed = 0;
};

template <class V>
void visitFields(SensorNoiseConfig& c, V&& v) {
  v("encoder_noise_rad", c.encoder_noise_rad, FieldInfo{"rad", nonNegative(0.1), "standard deviation of the joint encoder noise"});
  v("force_noise_n", c.force_noise_n, FieldInfo{"N", nonNegative(1000.0), "standard deviation of the ankle force sensor noise"});
  v("torque_noise_nm", c.torque_noise_nm, FieldInfo{"N·m", nonNegative(100.0), "standard deviation of the ankle torque sensor noise"});
  v("gyro_noise_rad_s", c.gyro_noise_rad_s, FieldInfo{"rad/s", nonNegative(10.0), "standard deviation of the gyrometer noise"});
  v("accelerometer_noise_m_s2", c.accelerometer_noise_m_s2,
    FieldInfo{"m/s^2", nonNegative(100.0), "standard deviation of the accelerometer noise"});
  v("imu_orientation_noise_rad", c.imu_orientation_noise_rad,
    FieldInfo{"rad", nonNegative(1.0), "standard deviation of the IMU orientation noise"});
  v("noise_seed", c.noise_seed, FieldInfo{"1", anyValue(), "seed of the sensor noise generator"});
}

// Joint servos: Bullet motors solving for the joint velocity gain * (target - q) / dt, with the
// impulse bounded by the URDF effort limit times dt.
struct ServoConfig {
  double servo_position_gain = 0.1;  // fraction of the position error corrected per physics step (100 /s at 1 kHz)
  double servo_velocity_gain = 1.0;
};

template <class V>
void visitFields(ServoConfig& c, V&& v) {
  v("servo_position_gain", c.servo_position_gain,
    FieldInfo{"1", fraction(), "fraction of the joint position error the servo corrects per physics step"});
  v("servo_velocity_gain", c.servo_velocity_gain, FieldInfo{"1", nonNegative(100.0), "velocity gain of the joint servo motors"});
}

// Which robot Bullet simulates. `ideal`: rigid feet, the per-step servo above, ideal sensors
// plus SensorNoiseConfig (today's plant, kept bit-identical). `realistic`: ankle flexibility,
// continuous-time servos with command latency, and F/T and IMU models (PlantConfig below).
enum class PlantModel { kIdeal, kRealistic };

inline const char* toString(PlantModel m) { return m == PlantModel::kIdeal ? "ideal" : "realistic"; }
inline bool parse(std::string_view text, PlantModel& m) {
  if (text == "ideal") m = PlantModel::kIdeal;
  else if (text == "realistic") m = PlantModel::kRealistic;
  else return false;
  return true;
}

// `simulation.plant.*`: the plant switch, the realistic plant's parts (ignored by `ideal`) and
// the pushes (both models): a list at absolute times, and one placed by the gait (StairPush).
struct PlantConfig {
  PlantModel model = PlantModel::kRealistic;
  AnkleFlexibilityConfig ankle;
  ServoModelConfig servo;
  SensorModelConfig sensors;
  std::vector<Push> pushes;  // applied with either model
  StairPush stair_push;      // flat keys push_*: one more push, placed by the gait
};

template <class V>
void visitFields(PlantConfig& c, V&& v) {
  v("model", c.model,
    FieldInfo{"", {},
              "'realistic' (ankle bushes, PD servos with latency, sensor models; runner/sim/README.md) or 'ideal' "
              "(rigid feet, per-step servo, ideal sensors)"});
  v("ankle", c.ankle);
  v("servo", c.servo);
  v("sensors", c.sensors);
  v("pushes", c.pushes, FieldInfo{"", {}, "external pushes: a list of {time_s, duration_s, force_x_n, force_y_n, force_z_n, link}"});
  visitFields(c.stair_push, v);
}

}  // namespace stairlab
