#include "stabilizer/AttitudeEstimator.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "stabilizer/Pendulum.h"

namespace stairlab {

AttitudeEstimator::AttitudeEstimator(const AttitudeEstimatorConfig& config) : config_(config) {}

void AttitudeEstimator::rotateBy(const Eigen::Vector3d& angular_velocity_rad_s, double dt_s) {
  const double angle = angular_velocity_rad_s.norm() * dt_s;
  if (angle > 0.0) {
    orientation_W_ = orientation_W_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, angular_velocity_rad_s.normalized()));
    orientation_W_.normalize();
  }
}

void AttitudeEstimator::reset() {
  orientation_W_.setIdentity();
  gyro_bias_rad_s_ = calibrated_gyro_bias_rad_s_;
  initialised_ = false;
  accelerometer_used_ = false;
}

void AttitudeEstimator::reset(const Eigen::Quaterniond& orientation_W, const Eigen::Vector3d& gyro_bias_rad_s) {
  orientation_W_ = orientation_W.normalized();
  gyro_bias_rad_s_ = gyro_bias_rad_s;
  initialised_ = true;
  accelerometer_used_ = false;
}

const Eigen::Quaterniond& AttitudeEstimator::update(const ImuSample& imu, double dt_s,
                                                    const Eigen::Vector3d& expected_acceleration_W) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("AttitudeEstimator::update: dt_s = " + std::to_string(dt_s));
  }
  const Eigen::Vector3d& a = imu.linear_acceleration_m_s2;
  const double a_norm = a.norm();
  if (!initialised_) {
    // Tilt that takes W's vertical onto the measured specific force, no yaw.
    if (a_norm > 0.0 && a.allFinite()) {
      orientation_W_ = Eigen::Quaterniond::FromTwoVectors(a / a_norm, Eigen::Vector3d::UnitZ());
      initialised_ = true;
    }
    accelerometer_used_ = initialised_;
    return orientation_W_;
  }
  // Prediction: the gyro, less the bias estimate, over the period.
  rotateBy(imu.angular_velocity_rad_s - gyro_bias_rad_s_, dt_s);
  // Correction: the predicted vertical against the accelerometer's.
  const Eigen::Vector3d f_W = expected_acceleration_W + Eigen::Vector3d(0.0, 0.0, kGravity_mps2);
  const double f_norm = f_W.norm();
  accelerometer_used_ = a_norm > 0.0 && f_norm > 0.0 && a.allFinite() &&
                        std::abs(a_norm - f_norm) <= config_.attitude_accel_gate_m_s2;
  if (accelerometer_used_) {
    const Eigen::Vector3d v_imu = orientation_W_.conjugate() * (f_W / f_norm);
    const Eigen::Vector3d error = (a / a_norm).cross(v_imu);
    gyro_bias_rad_s_ -= config_.attitude_ki * dt_s * error;
    rotateBy(config_.attitude_kp * error, dt_s);
  }
  return orientation_W_;
}

}  // namespace stairlab
