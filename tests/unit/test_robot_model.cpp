// The HRP-4 model as the controller sees it, and one-line errors for bad robot files.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "stabilizer/RobotModel.h"

namespace stairlab {
namespace {

const std::string kUrdf = std::string(STAIRLAB_SOURCE_DIR) + "/assets/hrp4/hrp4.urdf";

TEST(RobotModel, Hrp4HasThirtyBodyJointsAndItsMass) {
  const RobotModel model = loadRobotModel(kUrdf);
  EXPECT_EQ(model.numJoints(), 30);
  EXPECT_EQ(model.bodies.size(), 31u);  // root + one body per revolute joint, fixed links merged
  // Reference figures: 38.06 kg in all (including 0.27 kg of hands, merged into the wrists).
  EXPECT_NEAR(model.mass_kg, 38.06, 0.01);
  EXPECT_EQ(model.joints.front().name, "R_HIP_Y");
  for (const char* frame : {"l_sole", "r_sole", "imu", "LeftFootForceSensor", "RightFootForceSensor"})
    EXPECT_GE(model.frameIndex(frame), 0) << frame;
  const auto& knee = model.joints[model.jointIndex("R_KNEE_P")];
  EXPECT_NEAR(knee.lower_rad, 0.0122173, 1e-6);
  EXPECT_NEAR(knee.upper_rad, 2.1764255, 1e-6);
  EXPECT_NEAR(knee.effort_limit_nm, 242.76, 1e-9);
  for (size_t b = 1; b < model.bodies.size(); ++b) EXPECT_LT(model.bodies[b].parent, static_cast<int>(b));
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string errorOf(const std::string& path) {
  try {
    loadRobotModel(path).requireFrame("l_sole");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(RobotModel, MissingFileNamesTheFile) {
  const std::string message = errorOf("/nonexistent/robot.urdf");
  EXPECT_EQ(message, "/nonexistent/robot.urdf: cannot open robot file (expected a URDF path)");
}

TEST(RobotModel, MalformedXmlIsOneLineNamingTheFile) {
  const std::string path = writeTemp("stairlab_malformed.urdf", "<robot name='x'><link name='a'>");
  const std::string message = errorOf(path);
  EXPECT_EQ(message.rfind(path + ": malformed URDF", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(RobotModel, MissingSoleFrameIsNamed) {
  const std::string path = writeTemp("stairlab_nosole.urdf", R"(<robot name="x">
    <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <link name="b"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)");
  EXPECT_EQ(errorOf(path), path + ": missing frame (link) 'l_sole'");
}

}  // namespace
}  // namespace stairlab
