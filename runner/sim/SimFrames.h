// The bodies and frames of the simulated model (SimWorld::simModel()) that both worlds read every
// step, looked up once by name: each foot (its own body, below the ankle F/T sensor), its sole
// frame, its sensor frame, and the IMU frame on the root body.
#pragma once

#include <string>

#include "stabilizer/RobotModel.h"

namespace stairlab {

struct SimFrames {
  int left_foot_body = -1, right_foot_body = -1;        // bodies "l_foot", "r_foot"
  int left_sole_frame = -1, right_sole_frame = -1;      // frames "l_sole", "r_sole"
  int left_sensor_frame = -1, right_sensor_frame = -1;  // "LeftFootForceSensor", "RightFootForceSensor"
  int imu_frame = -1;                                   // "imu", on body 0

  int footBody(bool left) const { return left ? left_foot_body : right_foot_body; }
  int soleFrame(bool left) const { return left ? left_sole_frame : right_sole_frame; }
  int sensorFrame(bool left) const { return left ? left_sensor_frame : right_sensor_frame; }
};

// Throws std::invalid_argument (RobotModel::requireFrame) for a missing frame, std::runtime_error
// naming `urdf_path` for missing foot bodies or an IMU frame off the root body.
SimFrames findSimFrames(const RobotModel& sim_model, const std::string& urdf_path);

}  // namespace stairlab
