#include "runner/sim/IdealSensors.h"

namespace stairlab {

void addIdealSensorNoise(const SensorNoiseConfig& noise, std::mt19937& rng, SensorReadings& reading) {
  // A new distribution per reading: a normal draw left over from one reading (the generator makes
  // them in pairs) is dropped, not used by the next, as the numbers of every stored run assume.
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto noisy = [&](double sigma) { return sigma > 0.0 ? sigma * gauss(rng) : 0.0; };
  for (int j = 0; j < reading.joint_positions_rad.size(); ++j) reading.joint_positions_rad[j] += noisy(noise.encoder_noise_rad);
  for (Vector6d* wrench : {&reading.left_ankle_wrench, &reading.right_ankle_wrench})
    for (int i = 0; i < 3; ++i) {
      (*wrench)[i] += noisy(noise.torque_noise_nm);
      (*wrench)[3 + i] += noisy(noise.force_noise_n);
    }
  for (int i = 0; i < 3; ++i) {
    reading.imu_angular_velocity[i] += noisy(noise.gyro_noise_rad_s);
    reading.imu_linear_acceleration[i] += noisy(noise.accelerometer_noise_m_s2);
  }
  if (noise.imu_orientation_noise_rad > 0.0) {
    const Eigen::Vector3d e(noisy(noise.imu_orientation_noise_rad), noisy(noise.imu_orientation_noise_rad),
                            noisy(noise.imu_orientation_noise_rad));
    if (e.norm() > 0) reading.imu_orientation_W = Eigen::Quaterniond(Eigen::AngleAxisd(e.norm(), e.normalized())) * reading.imu_orientation_W;
  }
}

}  // namespace stairlab
