// Roll and pitch of the IMU from its gyro and accelerometer: a complementary filter with gyro-bias
// estimation (Mahony et al., IEEE TAC 2008, "explicit complementary filter"), standing in for the
// Kalman filter of HRP-4's IMU that the paper's observer reads. Yaw is integrated from the gyro
// only and is not meant to be used (the observer takes the controller's yaw).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stabilizer/FieldInfo.h"

namespace stairlab {

struct AttitudeEstimatorConfig {
  // k_P [1/s]: rate at which the tilt estimate is pulled toward the accelerometer's vertical; the
  // accelerometer's share is low-passed with time constant 1 / k_P. Project choice, 10 s: the
  // pelvis accelerations that are not the pattern's tilt the accelerometer's vertical, and on the
  // paper staircase (ideal plant, 1 kHz) the DCM error is 0.0084 m rms with 0.1, 0.0097 with 0.3,
  // 0.018 with 1 and the robot falls with 3 (0.0081 m from the exact IMU orientation).
  double attitude_kp = 0.1;
  // k_I [1/s²]: gain of the gyro-bias estimate; k_P² / 4 makes the tilt error's response
  // critically damped (s² + k_P s + k_I, double pole at −k_P / 2: a 20 s time constant).
  double attitude_ki = 0.0025;
  // The accelerometer is ignored in a cycle whose specific force differs from the expected one by
  // more than this [m/s²] (impacts, pushes): the gyro carries the estimate through them.
  double attitude_accel_gate_m_s2 = 3.0;
};

template <class V>
void visitFields(AttitudeEstimatorConfig& c, V&& v) {
  v("attitude_kp", c.attitude_kp,
    FieldInfo{"1/s", nonNegative(100.0), "tilt correction gain k_P of the IMU attitude filter (1/k_P: its time constant)"});
  v("attitude_ki", c.attitude_ki,
    FieldInfo{"1/s^2", nonNegative(100.0), "gyro-bias gain k_I of the IMU attitude filter (k_P^2/4: critically damped)"});
  v("attitude_accel_gate_m_s2", c.attitude_accel_gate_m_s2,
    FieldInfo{"m/s^2", positive(100.0), "accelerometer ignored when its specific force is this far from the expected one"});
}

// One IMU sample: both vectors in the IMU frame.
struct ImuSample {
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();    // gyro, with its bias
  Eigen::Vector3d linear_acceleration_m_s2 = Eigen::Vector3d::Zero();  // specific force (+g up at rest)
};

// Filter, per cycle of dt with gyro ω, accelerometer a (IMU frame) and q̂ the IMU frame in W:
//   q̂ ← q̂ ⊗ exp((ω − b̂) dt / 2)               prediction by the gyro, less its bias estimate
//   f̂_W = (a_exp + g e_z) / |a_exp + g e_z|    expected direction of the specific force in W
//                                               (a_exp: the acceleration the caller expects, e.g.
//                                               the walking pattern's; 0 when unknown)
//   v̂ = R(q̂)ᵀ f̂_W,  e = (a / |a|) × v̂          tilt error, zero when a is along v̂
//   b̂ ← b̂ − k_I e dt,  q̂ ← q̂ ⊗ exp(k_P e dt / 2)   correction (skipped, e = 0, when
//                                               | |a| − |a_exp + g e_z| | > gate), normalized.
// The samples of update k are taken at t_k and ω_k stands for the rate over [t_(k−1), t_k]: the
// result is the attitude at t_k. e is orthogonal to v̂, so yaw is never corrected: only roll and
// pitch are estimates. The first update sets the tilt from the accelerometer alone (zero yaw; the
// bias estimate starts from the calibrated bias, zero unless set). Allocation-free.
class AttitudeEstimator {
 public:
  explicit AttitudeEstimator(const AttitudeEstimatorConfig& config = {});

  // Forgets everything but the calibrated bias: the next update initialises its tilt from its
  // accelerometer sample and its bias estimate from calibratedGyroBias.
  void reset();
  // The gyro offsets measured before the run (the robot standing still: the mean of its gyro
  // readings), the bias estimate every reset() starts from [rad/s, IMU frame]. Zero by default.
  void setCalibratedGyroBias(const Eigen::Vector3d& gyro_bias_rad_s) { calibrated_gyro_bias_rad_s_ = gyro_bias_rad_s; }
  // Starts from a known orientation (IMU frame in W) and bias (IMU frame) [rad/s].
  void reset(const Eigen::Quaterniond& orientation_W,
             const Eigen::Vector3d& gyro_bias_rad_s = Eigen::Vector3d::Zero());

  // One cycle of dt_s [s] > 0; expected_acceleration_W [m/s²] as above. Returns the estimate.
  const Eigen::Quaterniond& update(const ImuSample& imu, double dt_s,
                                   const Eigen::Vector3d& expected_acceleration_W = Eigen::Vector3d::Zero());

  const Eigen::Quaterniond& orientation_W() const { return orientation_W_; }
  const Eigen::Vector3d& gyroBias_rad_s() const { return gyro_bias_rad_s_; }
  bool initialised() const { return initialised_; }
  // Whether the last update used the accelerometer (false when gated out).
  bool accelerometerUsed() const { return accelerometer_used_; }

 private:
  // q̂ ← q̂ ⊗ exp(w dt / 2), normalized (w in the IMU frame).
  void rotateBy(const Eigen::Vector3d& angular_velocity_rad_s, double dt_s);

  AttitudeEstimatorConfig config_;
  Eigen::Quaterniond orientation_W_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d gyro_bias_rad_s_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d calibrated_gyro_bias_rad_s_ = Eigen::Vector3d::Zero();
  bool initialised_ = false;
  bool accelerometer_used_ = false;
};

}  // namespace stairlab
