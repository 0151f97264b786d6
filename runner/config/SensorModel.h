// The realistic plant's sensors: ankle force/torque sensors and the IMU's gyro and accelerometer
// with white noise, a constant bias drawn once per run (seeded) and one control period of latency;
// the F/T readings pass the first-order low-pass the robot applies, the accelerometer its
// anti-aliasing low-pass. Noise and filters are specified per reading and in continuous time, so
// what the controller sees does not depend on the physics rate.
#pragma once

#include <cmath>
#include <cstdint>

#include "stabilizer/FieldInfo.h"

namespace stairlab {

// Default levels are assumed, not measured on HRP-4: those of a typical strain-gauge 6-axis F/T
// sensor (noise 0.5 N and 0.02 N m per reading, offsets of about 1 N left after calibration) and a
// MEMS IMU (gyro noise 0.003 rad/s per reading, bias 0.002 rad/s; accelerometer 0.02 and
// 0.05 m/s²). Set any of them to 0 to remove that effect.
struct SensorModelConfig {
  double sensor_latency_s = 0.005;        // one control period
  double ft_cutoff_hz = 50.0;             // first-order low-pass on the F/T readings
  double ft_force_noise_n = 0.5;
  double ft_torque_noise_nm = 0.02;
  double ft_force_bias_n = 1.0;
  double ft_torque_bias_nm = 0.05;
  double gyro_white_noise_rad_s = 0.003;
  double gyro_bias_rad_s = 0.002;
  double accel_cutoff_hz = 100.0;         // the accelerometer's anti-aliasing low-pass
  double accel_white_noise_m_s2 = 0.02;
  double accel_bias_m_s2 = 0.05;
  // Before a run the robot stands still this long while the gyro offsets are averaged, as robots
  // calibrate their gyros at rest; the controller's attitude filter starts from that mean instead
  // of zero (project choice, 5 s: the residual is white noise / sqrt(1000 readings at 200 Hz),
  // about 1e-4 rad/s against the 2e-3 rad/s bias). 0: no calibration.
  double gyro_calibration_s = 5.0;
};

template <class V>
void visitFields(SensorModelConfig& c, V&& v) {
  v("sensor_latency_s", c.sensor_latency_s,
    FieldInfo{"s", nonNegative(0.1), "age of every reading the controller gets (whole physics steps)"});
  v("ft_cutoff_hz", c.ft_cutoff_hz, FieldInfo{"Hz", positive(1e4), "cut-off of the F/T sensors' first-order low-pass"});
  v("ft_force_noise_n", c.ft_force_noise_n,
    FieldInfo{"N", nonNegative(1e3), "standard deviation of the white noise on each F/T force reading"});
  v("ft_torque_noise_nm", c.ft_torque_noise_nm,
    FieldInfo{"N·m", nonNegative(1e2), "standard deviation of the white noise on each F/T torque reading"});
  v("ft_force_bias_n", c.ft_force_bias_n,
    FieldInfo{"N", nonNegative(1e3), "standard deviation of the per-run constant offset of each F/T force axis"});
  v("ft_torque_bias_nm", c.ft_torque_bias_nm,
    FieldInfo{"N·m", nonNegative(1e2), "standard deviation of the per-run constant offset of each F/T torque axis"});
  v("gyro_white_noise_rad_s", c.gyro_white_noise_rad_s,
    FieldInfo{"rad/s", nonNegative(10.0), "standard deviation of the white noise on each gyro reading"});
  v("gyro_bias_rad_s", c.gyro_bias_rad_s,
    FieldInfo{"rad/s", nonNegative(10.0), "standard deviation of the per-run constant gyro bias per axis"});
  v("accel_cutoff_hz", c.accel_cutoff_hz,
    FieldInfo{"Hz", positive(1e4), "cut-off of the accelerometer's first-order anti-aliasing low-pass"});
  v("accel_white_noise_m_s2", c.accel_white_noise_m_s2,
    FieldInfo{"m/s^2", nonNegative(100.0), "standard deviation of the white noise on each accelerometer reading"});
  v("accel_bias_m_s2", c.accel_bias_m_s2,
    FieldInfo{"m/s^2", nonNegative(100.0), "standard deviation of the per-run constant accelerometer bias per axis"});
  v("gyro_calibration_s", c.gyro_calibration_s,
    FieldInfo{"s", nonNegative(600.0),
              "gyro offsets averaged standing still this long before the run; the attitude filter starts from them (0: from zero)"});
}

// Weight of the new sample in a first-order low-pass of cut-off f over a step dt (exact for a
// signal held over the step): y ← y + α (x − y), α = 1 − exp(−2π f dt).
inline double lowPassWeight(double cutoff_hz, double dt_s) { return 1.0 - std::exp(-2.0 * M_PI * cutoff_hz * dt_s); }

// Standard normal draw for one sensor channel at one instant, a pure function of (seed, time,
// channel): counter-based (SplitMix64 hashing, Box-Muller), so that a reading taken at time t has
// the same noise at every physics rate and the noise does not depend on how many steps ran before.
inline std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

inline double gaussianAt(std::uint64_t seed, double time_s, int channel) {
  const auto time_us = static_cast<std::uint64_t>(std::llround(time_s * 1e6));
  const std::uint64_t h = splitMix64(splitMix64(seed ^ splitMix64(time_us)) + static_cast<std::uint64_t>(channel));
  const std::uint64_t g = splitMix64(h);
  const double u1 = (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53;  // (0, 1)
  const double u2 = static_cast<double>(g >> 11) * 0x1.0p-53;          // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace stairlab
