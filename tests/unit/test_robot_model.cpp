// The HRP-4 model as the controller sees it, and one-line errors for bad robot files.
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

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

// fuzz_urdf (fuzz/regressions/fuzz_urdf/): TinyXML 2.6 under urdfdom skips a multi-byte character
// by its lead byte's length and read past the end of the text when a lead byte came last; text
// that is not UTF-8 is now refused before it is parsed, naming the byte.
TEST(RobotModel, TextThatIsNotUtf8IsRefusedNamingTheByte) {
  const std::string valid = R"(<robot name="x"><link name="a"/></robot>)";
  for (const auto& [text, at] : std::vector<std::pair<std::string, size_t>>{
           {valid + "\xeb", valid.size()},                        // a 3-byte lead byte at the end
           {"<robot name=\"\xc3\x28\"/>", 13},                    // a bad continuation byte
           {"<robot name=\"\xe0\x80\xaf\"/>", 13},                // an overlong form of '/'
           {"<robot name=\"\xed\xa0\x80\"/>", 13},                // a surrogate
           {"<robot name=\"\xff\"/>", 13}}) {
    const std::string path = writeTemp("stairlab_not_utf8.urdf", text);
    EXPECT_EQ(errorOf(path), path + ": malformed URDF (byte " + std::to_string(at) + " is not UTF-8 text)");
  }
  // UTF-8 itself still reaches the parser (and fails there for want of joints, not as text).
  const std::string path = writeTemp("stairlab_utf8.urdf", "<robot name=\"fu\xc3\x9f \xe2\x82\xac \xf0\x9f\xa6\xb6\"><link name=\"a\"/></robot>");
  EXPECT_EQ(errorOf(path).find("is not UTF-8"), std::string::npos) << errorOf(path);
}

TEST(RobotModel, MissingSoleFrameIsNamed) {
  const std::string path = writeTemp("stairlab_nosole.urdf", R"(<robot name="x">
    <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <link name="b"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)");
  EXPECT_EQ(errorOf(path), path + ": missing frame (link) 'l_sole'");
}

// A two-link robot whose child link "shin" has the given <inertial> body.
std::string urdfWithShin(const std::string& name, const std::string& mass, const std::string& inertia) {
  return writeTemp(name, R"(<robot name="x">
    <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <link name="shin"><inertial><mass value=")" + mass + R"("/><inertia )" + inertia + R"(/></inertial></link>
    <joint name="j" type="revolute"><parent link="a"/><child link="shin"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)");
}

constexpr const char* kUnitInertia = R"(ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1")";

// Before this check a negative or NaN mass was dropped silently and the run looked like a fall.
TEST(RobotModel, BadLinkMassOrInertiaIsAnErrorNamingTheLink) {
  struct Case {
    const char* file;
    const char* mass;
    const char* inertia;
    const char* message;
  };
  const Case cases[] = {
      {"stairlab_negative_mass.urdf", "-2.5", kUnitInertia, "link 'shin': mass -2.5 kg (expected a finite mass >= 0)"},
      // urdfdom cannot parse "nan" and would drop the whole <inertial>.
      {"stairlab_nan_mass.urdf", "nan", kUnitInertia,
       "link 'shin': malformed URDF (Inertial: mass [nan] is not a float)"},
      {"stairlab_inf_mass.urdf", "1e999", kUnitInertia,
       "link 'shin': malformed URDF (Inertial: mass [1e999] is not a float)"},
      {"stairlab_negative_inertia.urdf", "1.5", R"(ixx="0.1" ixy="0" ixz="0" iyy="-0.1" iyz="0" izz="0.1")",
       "link 'shin': inertia (ixx, iyy, izz, ixy, ixz, iyz) = (0.1, -0.1, 0.1, 0, 0, 0) kg m^2 is not positive "
       "definite (expected a symmetric positive definite matrix for mass 1.5 kg)"},
      // Positive diagonal, but ixy = 0.2 > sqrt(ixx iyy): eigenvalues 0.3 and -0.1.
      {"stairlab_indefinite_inertia.urdf", "1.5", R"(ixx="0.1" ixy="0.2" ixz="0" iyy="0.1" iyz="0" izz="0.1")",
       "link 'shin': inertia (ixx, iyy, izz, ixy, ixz, iyz) = (0.1, 0.1, 0.1, 0.2, 0, 0) kg m^2 is not positive "
       "definite (expected a symmetric positive definite matrix for mass 1.5 kg)"},
      {"stairlab_zero_inertia.urdf", "1.5", R"(ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0")",
       "link 'shin': inertia (ixx, iyy, izz, ixy, ixz, iyz) = (0, 0, 0, 0, 0, 0) kg m^2 is not positive "
       "definite (expected a symmetric positive definite matrix for mass 1.5 kg)"},
  };
  for (const Case& c : cases) {
    const std::string path = urdfWithShin(c.file, c.mass, c.inertia);
    EXPECT_EQ(errorOf(path), path + ": " + c.message);
  }
}

// A two-link robot whose joint "knee" has the given <limit> attributes.
std::string urdfWithLimit(const std::string& name, const std::string& limit) {
  return writeTemp(name, R"(<robot name="x">
    <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <link name="b"/>
    <joint name="knee" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
      <limit )" + limit + R"(/></joint></robot>)");
}

// Swapped limits (an empty range) and negative bounds are the URDF's error, naming the joint and
// the file: before, swapped limits surfaced as a half-sitting angle outside [upper, lower].
TEST(RobotModel, BadJointLimitsAreAnErrorNamingTheJoint) {
  struct Case {
    const char* file;
    const char* limit;
    const char* message;
  };
  const Case cases[] = {
      {"stairlab_swapped_limits.urdf", R"(lower="0.5" upper="-0.5" effort="1" velocity="1")",
       "joint 'knee': <limit> lower 0.5 > upper -0.5 rad (expected lower <= upper)"},
      {"stairlab_negative_effort.urdf", R"(lower="-1" upper="1" effort="-3" velocity="1")",
       "joint 'knee': <limit> effort -3 N m (expected a number >= 0)"},
      {"stairlab_negative_velocity.urdf", R"(lower="-1" upper="1" effort="1" velocity="-2")",
       "joint 'knee': <limit> velocity -2 rad/s (expected a number >= 0)"},
  };
  for (const Case& c : cases) {
    const std::string path = urdfWithLimit(c.file, c.limit);
    EXPECT_EQ(errorOf(path), path + ": " + c.message);
  }
  const std::string point = urdfWithLimit("stairlab_point_limits.urdf", R"(lower="0.2" upper="0.2" effort="1" velocity="1")");
  EXPECT_EQ(errorOf(point), point + ": missing frame (link) 'l_sole'") << "equal limits (a joint held still) load";
}

// A massless link (a frame holder) needs no inertia; its robot loads with the other link's mass.
TEST(RobotModel, MasslessLinkIsAccepted) {
  const std::string path = urdfWithShin("stairlab_massless.urdf", "0", R"(ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0")");
  EXPECT_DOUBLE_EQ(loadRobotModel(path).mass_kg, 1.0);
}

}  // namespace
}  // namespace stairlab
