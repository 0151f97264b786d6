// The realistic plant's sensor chain, one code for both engines: F/T and accelerometer low-pass,
// per-run offsets, white noise that depends only on (seed, reading time, channel), and the sensor
// latency as a ring of whole physics steps. An engine hands it each step's true readings.
#pragma once

#include <random>

#include "runner/sim/DelayLine.h"
#include "runner/config/PlantConfig.h"
#include "runner/config/SensorModel.h"
#include "runner/sim/SimWorld.h"

namespace stairlab {

class RealisticSensorChain {
 public:
  // Sizes the ring for config.sensor_latency_s at dt_s, fills it with `initial`, and draws the
  // offsets from `rng` (left F/T, right F/T, gyro, accelerometer: the order fixes the numbers).
  void start(const SensorModelConfig& config, double dt_s, const SensorReadings& initial, std::mt19937& rng);
  // A new run from time 0: the filters take the next reading as their state.
  void restart() { filters_primed_ = false; }
  // `truth` holds this step's true joint states, raw ankle wrenches (sensor frame), IMU angular
  // velocity and proper acceleration (IMU frame) and orientation; it is overwritten with the noisy
  // reading. Returns the reading of sensor_latency_s ago. Allocates nothing.
  const SensorReadings& update(SensorReadings& truth, double time_s, const SensorNoiseConfig& noise);
  // The mean gyro reading [rad/s, IMU frame] of the robot standing still (true rate 0) over the
  // config's gyro_calibration_s before time 0, one reading per reading_period_s: the bias plus the
  // average of the readings' white noise (drawn at negative times, so no reading of the run
  // repeats). Zero when gyro_calibration_s is 0.
  Eigen::Vector3d gyroCalibration(std::uint64_t noise_seed, double reading_period_s) const;

 private:
  SensorModelConfig config_;
  double dt_s_ = 0.001;
  DelayLine<SensorReadings> delay_;
  Vector6d left_ft_filtered_ = Vector6d::Zero(), right_ft_filtered_ = Vector6d::Zero();
  Eigen::Vector3d accel_filtered_ = Eigen::Vector3d::Zero();
  Vector6d left_ft_bias_ = Vector6d::Zero(), right_ft_bias_ = Vector6d::Zero();
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero(), accel_bias_ = Eigen::Vector3d::Zero();
  bool filters_primed_ = false;
};

}  // namespace stairlab
