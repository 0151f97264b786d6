// DCM observer (paper, Appendix "DCM observer"; controller-facts "Observer"): floating-base pose
// from the IMU's roll and pitch (estimated here from its gyro and accelerometer by
// AttitudeEstimator, or taken from its orientation output), a reference yaw and the anchor-point
// assumption; CoM by forward
// kinematics of the encoders, its velocity by low-pass filtered finite differences; the DCM; and
// the measured net wrench, ZMP and per-foot wrenches from the two ankle force sensors.
#pragma once

#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stabilizer/AttitudeEstimator.h"
#include "stabilizer/FieldInfo.h"
#include "stabilizer/Kinematics.h"
#include "stabilizer/RobotModel.h"

namespace stairlab {

using Wrench6d = Eigen::Matrix<double, 6, 1>;  // [torque (N m); force (N)]

// Where the observer's roll and pitch come from.
enum class AttitudeSource {
  kEstimator,       // "estimator": AttitudeEstimator on the gyro and accelerometer (paper: Kalman filter)
  kImuOrientation,  // "imu_orientation": the IMU's own orientation output, unfiltered
};

const char* toString(AttitudeSource source);  // "estimator" / "imu_orientation"
// Parses the names above; returns false (and leaves `source` unchanged) on anything else.
bool parse(std::string_view text, AttitudeSource& source);

struct DcmObserverConfig {
  // Time constant T [s] of the first-order low-pass on the CoM finite differences
  // (controller-facts: 0.01 s); 0 passes the raw finite difference through.
  double com_velocity_filter_s = 0.01;
  // Net vertical force [N] below which the measured ZMP is undefined (status kNoContact). Project
  // choice: the paper's minimum pressure of one foot (15 N), about 4 % of HRP-4's weight; below
  // it a moment-sensor error of 0.1 N m already moves the ZMP by more than 6 mm.
  double zmp_min_force_n = 15.0;
  AttitudeSource attitude_source = AttitudeSource::kEstimator;
  AttitudeEstimatorConfig attitude;  // keys flat in the observer's group: `attitude_kp`, ...
};

template <class V>
void visitFields(DcmObserverConfig& c, V&& v) {
  v("com_velocity_filter_s", c.com_velocity_filter_s,
    FieldInfo{"s", nonNegative(1.0), "time constant of the low-pass on the CoM finite differences (0: none)"});
  v("zmp_min_force_n", c.zmp_min_force_n, FieldInfo{"N", nonNegative(1000.0), "net vertical force below which the measured ZMP is undefined"});
  v("attitude_source", c.attitude_source,
    FieldInfo{"", Domain{}, "roll and pitch from the gyro and accelerometer filter (estimator) or the IMU's orientation"});
  visitFields(c.attitude, v);
}


// Names of the model frames the observer reads (HRP-4's by default).
struct DcmObserverFrames {
  std::string imu = "imu";
  std::string left_sole = "l_sole";
  std::string right_sole = "r_sole";
  std::string left_sensor = "LeftFootForceSensor";
  std::string right_sensor = "RightFootForceSensor";
};

// Sensor readings and plan data of one control cycle.
struct DcmObserverInput {
  Eigen::VectorXd joints_rad;  // encoder angles, model joint order (size n) [rad]
  // Orientation of the imu frame in W as the IMU's own output gives it; only its roll and pitch
  // are used, and only with attitude_source imu_orientation.
  Eigen::Quaterniond imu_orientation_W = Eigen::Quaterniond::Identity();
  // Gyro [rad/s] and accelerometer (specific force) [m/s²] in the imu frame, for the estimator,
  // and the acceleration [m/s²] in W the caller expects of the imu (e.g. the pattern's CoM's).
  Eigen::Vector3d imu_angular_velocity_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d imu_linear_acceleration_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d expected_acceleration_W = Eigen::Vector3d::Zero();
  // Yaw [rad] given to the imu frame instead of the IMU's (which drifts), e.g. meanContactYaw() of
  // the planned contacts.
  double reference_yaw_rad = 0.0;
  // Ankle sensor wrenches exerted by the ground on each foot, about the sensor frame origin, in
  // the sensor frame, foot weight removed.
  Wrench6d left_wrench_sensor = Wrench6d::Zero();
  Wrench6d right_wrench_sensor = Wrench6d::Zero();
  // Planned (desired) sole poses in W, from the footstep plan.
  Eigen::Isometry3d left_contact_W = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d right_contact_W = Eigen::Isometry3d::Identity();
  double pressure_ratio = 0.5;  // rho in [0, 1]: the left foot's share of the load
  double com_height_m = 0.78;   // LIPM height h above the support surface, gives omega [m]
  double zmp_height_W_m = 0.0;  // height in W of the support surface, the ZMP's plane [m]

  DcmObserverInput() = default;
  explicit DcmObserverInput(const RobotModel& model) : joints_rad(Eigen::VectorXd::Zero(model.numJoints())) {}
};

enum class ZmpStatus {
  kValid,      // net vertical force >= zmp_min_force_n
  kNoContact,  // net vertical force below it: zmp_W is the wrench reference point (finite)
};

const char* toString(ZmpStatus status);  // "valid" / "no_contact"

// Measured wrench of one foot, from its ankle sensor and the estimated kinematics.
struct FootWrenchEstimate {
  Eigen::Isometry3d X_W_sole = Eigen::Isometry3d::Identity();  // estimated sole pose in W
  Wrench6d wrench_sole = Wrench6d::Zero();        // sole frame axes, about the sole origin
  Wrench6d wrench_W_at_sole = Wrench6d::Zero();   // W axes, about the sole origin
};

// Outputs of one cycle plus the filter memory. Plain data; all positions in W [m].
struct DcmObserverState {
  Eigen::Isometry3d X_W_base = Eigen::Isometry3d::Identity();  // estimated root body pose
  Eigen::Vector3d anchor_W = Eigen::Vector3d::Zero();  // rho p_left + (1 - rho) p_right, planned
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d comd_W = Eigen::Vector3d::Zero();    // filtered CoM velocity [m/s]
  Eigen::Vector3d dcm_W = Eigen::Vector3d::Zero();     // xi = c + cdot / omega
  double omega = 0.0;                                  // sqrt(g / h) [1/s]
  // Net contact wrench (sum of both feet) in W axes, about wrench_point_W: the planned anchor
  // projected on the ZMP plane (a point near the robot, never W's origin).
  Eigen::Vector3d wrench_point_W = Eigen::Vector3d::Zero();
  Wrench6d net_wrench_W = Wrench6d::Zero();
  Eigen::Vector3d zmp_W = Eigen::Vector3d::Zero();  // on the plane z = zmp_height_W_m
  ZmpStatus zmp_status = ZmpStatus::kNoContact;
  FootWrenchEstimate left, right;
  int cycles = 0;  // updates since construction or reset(); 0 means no previous CoM
};

// Yaw [rad] of the mean heading of two sole frames: the direction of the sum of their x axes
// projected on the horizontal plane (circular mean, no wrap-around jump).
double meanContactYaw(const Eigen::Isometry3d& left_W, const Eigen::Isometry3d& right_W);

// One observer per robot and run. Keeps a reference to `model`, which must outlive it.
// Per cycle, with R_W_imu from the attitude source and yaw replaced by the reference yaw:
//   R_W_base = Rz(yaw_ref − yaw(R_W_imu)) R_W_imu R_base_imu(q)^T
//   p_W_base: R_W_base (rho p_base_l(q) + (1 − rho) p_base_r(q)) + p_W_base = anchor_W
//   c = X_W_base c_base(q);   cdot_k = cdot_(k−1) + a ((c_k − c_(k−1)) / dt − cdot_(k−1)),
//   a = 1 − exp(−dt / T) (exact first-order response to a difference held over dt; 0 on the first
//   cycle);  xi = c + cdot / omega;  zmp = (r_x − tau_y / f_z, r_y + tau_x / f_z, h_zmp)
// with (tau, f) the net wrench about r = wrench_point_W (r_z = h_zmp).
class DcmObserver {
 public:
  // Throws std::invalid_argument for a bad config or a frame missing from the model.
  explicit DcmObserver(const RobotModel& model, const DcmObserverConfig& config = {},
                       const DcmObserverFrames& frames = {});

  // Runs one cycle of dt_s [s] (> 0) and returns the new state. Throws std::invalid_argument
  // ("DcmObserver::update: <what> = <value>") for a joints_rad of the wrong size, dt_s <= 0,
  // a pressure ratio outside [0, 1] or a non-positive CoM height. Allocation-free.
  const DcmObserverState& update(const DcmObserverInput& input, double dt_s);

  // Forgets the previous CoM (the next update starts from zero velocity again) and the attitude
  // (the estimator restarts from its next accelerometer sample).
  void reset();

  const DcmObserverState& state() const { return state_; }
  const DcmObserverConfig& config() const { return config_; }
  // Estimated configuration of the last update (base pose and encoder angles).
  const Configuration& configuration() const { return configuration_; }
  const AttitudeEstimator& attitudeEstimator() const { return attitude_; }
  // The gyro offsets measured standing still before the run: the attitude filter's starting bias.
  void setCalibratedGyroBias(const Eigen::Vector3d& gyro_bias_rad_s) { attitude_.setCalibratedGyroBias(gyro_bias_rad_s); }

 private:
  const RobotModel& model_;
  DcmObserverConfig config_;
  int imu_frame_, left_sole_frame_, right_sole_frame_, left_sensor_frame_, right_sensor_frame_;
  Configuration root_configuration_;  // base at the identity: kinematics relative to the root
  KinematicsData root_data_;
  Configuration configuration_;
  AttitudeEstimator attitude_;
  DcmObserverState state_;
};

}  // namespace stairlab
