#include "runner/sim/RealisticSensorChain.h"

namespace stairlab {

void RealisticSensorChain::start(const SensorModelConfig& config, double dt_s, const SensorReadings& initial,
                                 std::mt19937& rng) {
  config_ = config;
  dt_s_ = dt_s;
  delay_.start(config.sensor_latency_s, dt_s, initial);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (Vector6d* bias : {&left_ft_bias_, &right_ft_bias_})
    for (int i = 0; i < 6; ++i) (*bias)[i] = (i < 3 ? config.ft_torque_bias_nm : config.ft_force_bias_n) * gauss(rng);
  for (int i = 0; i < 3; ++i) gyro_bias_[i] = config.gyro_bias_rad_s * gauss(rng);
  for (int i = 0; i < 3; ++i) accel_bias_[i] = config.accel_bias_m_s2 * gauss(rng);
  filters_primed_ = false;
}

Eigen::Vector3d RealisticSensorChain::gyroCalibration(std::uint64_t noise_seed, double reading_period_s) const {
  const long readings = std::lround(config_.gyro_calibration_s / reading_period_s);
  if (readings <= 0) return Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (long k = 1; k <= readings; ++k) {
    const double t = -static_cast<double>(k) * reading_period_s;
    for (int i = 0; i < 3; ++i) sum[i] += config_.gyro_white_noise_rad_s * gaussianAt(noise_seed, t, i);
  }
  return gyro_bias_ + sum / static_cast<double>(readings);
}

const SensorReadings& RealisticSensorChain::update(SensorReadings& r, double time_s, const SensorNoiseConfig& noise) {
  int channel = 0;
  auto noisy = [&](double sigma) {
    const int c = channel++;
    return sigma > 0.0 ? sigma * gaussianAt(noise.noise_seed, time_s, c) : 0.0;
  };
  for (int j = 0; j < r.joint_positions_rad.size(); ++j) r.joint_positions_rad[j] += noisy(noise.encoder_noise_rad);

  if (!filters_primed_) {
    left_ft_filtered_ = r.left_ankle_wrench;
    right_ft_filtered_ = r.right_ankle_wrench;
    accel_filtered_ = r.imu_linear_acceleration;
    filters_primed_ = true;
  }
  const double a_ft = lowPassWeight(config_.ft_cutoff_hz, dt_s_);
  const double a_acc = lowPassWeight(config_.accel_cutoff_hz, dt_s_);
  left_ft_filtered_ += a_ft * (r.left_ankle_wrench - left_ft_filtered_);
  right_ft_filtered_ += a_ft * (r.right_ankle_wrench - right_ft_filtered_);
  accel_filtered_ += a_acc * (r.imu_linear_acceleration - accel_filtered_);

  r.left_ankle_wrench = left_ft_filtered_ + left_ft_bias_;
  r.right_ankle_wrench = right_ft_filtered_ + right_ft_bias_;
  for (int i = 0; i < 3; ++i) {
    r.left_ankle_wrench[i] += noisy(config_.ft_torque_noise_nm);
    r.left_ankle_wrench[3 + i] += noisy(config_.ft_force_noise_n);
    r.right_ankle_wrench[i] += noisy(config_.ft_torque_noise_nm);
    r.right_ankle_wrench[3 + i] += noisy(config_.ft_force_noise_n);
  }
  r.imu_angular_velocity += gyro_bias_;
  r.imu_linear_acceleration = accel_filtered_ + accel_bias_;
  for (int i = 0; i < 3; ++i) {
    r.imu_angular_velocity[i] += noisy(config_.gyro_white_noise_rad_s);
    r.imu_linear_acceleration[i] += noisy(config_.accel_white_noise_m_s2);
  }
  // The robot's own attitude output (kept for controllers that read it; the controller's observer
  // estimates roll and pitch from the gyro and accelerometer instead): the true orientation, plus
  // simulation.imu_orientation_noise_rad if set.
  if (noise.imu_orientation_noise_rad > 0.0) {
    const Eigen::Vector3d e(noisy(noise.imu_orientation_noise_rad), noisy(noise.imu_orientation_noise_rad),
                            noisy(noise.imu_orientation_noise_rad));
    if (e.norm() > 0) r.imu_orientation_W = Eigen::Quaterniond(Eigen::AngleAxisd(e.norm(), e.normalized())) * r.imu_orientation_W;
  }
  r.time_s = time_s;

  if (time_s > 0.0) return delay_.push(r);
  delay_.fill(r);  // a new run: no older reading exists
  return r;
}

}  // namespace stairlab
