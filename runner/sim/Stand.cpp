#include "runner/sim/Stand.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "runner/common/OutputFields.h"
#include "runner/common/Statistics.h"
#include "stabilizer/ContactWrenchCone.h"
#include "stabilizer/Pendulum.h"

namespace stairlab {

Eigen::Vector2d copOf(const Vector6d& w) {
  const double fz = w[5];
  if (std::abs(fz) < 1e-9) return Eigen::Vector2d::Zero();
  return Eigen::Vector2d(-w[1] / fz, w[0] / fz);
}

StandResult runStand(SimWorld& world, const Configuration& q0, double duration_s) {
  const RobotModel& model = world.simModel();
  world.reset(q0);
  const int steps = static_cast<int>(std::lround(duration_s / world.physicsStep()));
  const int lsole = model.requireFrame("l_sole"), rsole = model.requireFrame("r_sole");
  const int lsensor = model.requireFrame("LeftFootForceSensor"), rsensor = model.requireFrame("RightFootForceSensor");
  auto framePoseNow = [&](int frame) {
    return world.bodyPose(model.frames[frame].body) * model.frames[frame].X_body_frame;
  };
  const Eigen::Isometry3d X_lsole_lsensor = framePoseNow(lsole).inverse() * framePoseNow(lsensor);
  const Eigen::Isometry3d X_rsole_rsensor = framePoseNow(rsole).inverse() * framePoseNow(rsensor);
  const Eigen::Vector3d base0 = world.truth().base_position_W;
  const Eigen::Vector3d lsole0 = framePoseNow(lsole).translation(), rsole0 = framePoseNow(rsole).translation();
  StandResult r;
  r.duration_s = duration_s;
  std::vector<double> step_us;
  step_us.reserve(steps);
  int window = 0;
  const double weight = model.mass_kg * kGravity_mps2;
  const auto wall_start = std::chrono::steady_clock::now();
  for (int i = 0; i < steps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    world.step();
    step_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    const GroundTruth& truth = world.truth();
    const Eigen::Vector3d z = truth.base_orientation_W * Eigen::Vector3d::UnitZ();
    r.base_tilt_rad = std::max(r.base_tilt_rad, std::acos(std::clamp(z.z(), -1.0, 1.0)));
    const Eigen::Isometry3d X_W_lsole = framePoseNow(lsole), X_W_rsole = framePoseNow(rsole);
    r.foot_slip_max_m = std::max({r.foot_slip_max_m, (X_W_lsole.translation() - lsole0).head<2>().norm(),
                                  (X_W_rsole.translation() - rsole0).head<2>().norm()});
    if (r.non_foot_contact.empty()) r.non_foot_contact = truth.non_foot_contact;
    if (i < steps / 2) continue;
    ++window;
    const SensorReadings& s = world.sensors();
    const Vector6d left_sole = wrenchTransform(X_lsole_lsensor) * s.left_ankle_wrench;
    const Vector6d right_sole = wrenchTransform(X_rsole_rsensor) * s.right_ankle_wrench;
    // Sensed vertical force: the sole-frame normal force turned to W's z (feet are flat here).
    const double sensed_fz = (X_W_lsole.linear() * left_sole.tail<3>()).z() + (X_W_rsole.linear() * right_sole.tail<3>()).z();
    r.force_ratio += sensed_fz / weight;
    r.truth_force_ratio += (truth.left_contact_wrench_W[5] + truth.right_contact_wrench_W[5]) / weight;
    r.cop_left_m += copOf(left_sole);
    r.cop_right_m += copOf(right_sole);
    auto inSole = [](const Eigen::Isometry3d& X_W_sole, const Vector6d& w_W) {
      Vector6d out;
      out.head<3>() = X_W_sole.linear().transpose() * w_W.head<3>();
      out.tail<3>() = X_W_sole.linear().transpose() * w_W.tail<3>();
      return out;
    };
    const Vector6d tl = inSole(X_W_lsole, truth.left_contact_wrench_W);
    const Vector6d tr = inSole(X_W_rsole, truth.right_contact_wrench_W);
    r.sensor_force_error_max_n = std::max({r.sensor_force_error_max_n, (tl.tail<3>() - left_sole.tail<3>()).norm(),
                                           (tr.tail<3>() - right_sole.tail<3>()).norm()});
    r.sensor_cop_error_max_m = std::max({r.sensor_cop_error_max_m, (copOf(tl) - copOf(left_sole)).norm(),
                                         (copOf(tr) - copOf(right_sole)).norm()});
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (window > 0) {
    r.force_ratio /= window;
    r.truth_force_ratio /= window;
    r.cop_left_m /= window;
    r.cop_right_m /= window;
  }
  r.base_drift_m = (world.truth().base_position_W - base0).norm();
  r.physics_step_median_us = quantile(step_us, 0.5);
  r.realtime_factor = r.wall_time_s > 0 ? duration_s / r.wall_time_s : 0.0;
  return r;
}

JsonObject StandResult::toJson() const { return fieldsJson(*this); }

}  // namespace stairlab
