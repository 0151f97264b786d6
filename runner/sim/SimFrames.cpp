#include "runner/sim/SimFrames.h"

#include <stdexcept>

namespace stairlab {

SimFrames findSimFrames(const RobotModel& sim_model, const std::string& urdf_path) {
  SimFrames f;
  f.left_foot_body = sim_model.bodyIndex("l_foot");
  f.right_foot_body = sim_model.bodyIndex("r_foot");
  f.left_sole_frame = sim_model.requireFrame("l_sole");
  f.right_sole_frame = sim_model.requireFrame("r_sole");
  f.left_sensor_frame = sim_model.requireFrame("LeftFootForceSensor");
  f.right_sensor_frame = sim_model.requireFrame("RightFootForceSensor");
  f.imu_frame = sim_model.requireFrame("imu");
  if (f.left_foot_body < 0 || f.right_foot_body < 0)
    throw std::runtime_error(urdf_path + ": missing foot links 'l_foot'/'r_foot' below the ankle sensors");
  if (sim_model.frames[f.imu_frame].body != 0)
    throw std::runtime_error(urdf_path + ": frame 'imu' is not on the root link '" + sim_model.bodies[0].name + "'");
  return f;
}

}  // namespace stairlab
