// Immutable kinematic and inertial model of a floating-base robot, read once from a URDF.
// Fixed joints are merged into their parents (mass, CoM and inertia combined; their child links
// kept as named frames), so the controller sees one body per revolute joint plus the root.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

namespace stairlab {

struct RobotModelOptions {
  // Links whose fixed joint is kept as a separate rigid body instead of being merged (the
  // simulator keeps the feet apart so that the ankle force sensor sits on a real joint).
  std::vector<std::string> keep_fixed_links;
  // Revolute joints locked at an angle (rad): treated as fixed joints and merged, so the model
  // and the simulation have fewer bodies (e.g. arms and neck held at half-sitting).
  std::vector<std::pair<std::string, double>> locked_joints;
};

struct CollisionShape {
  enum class Type { kBox, kSphere, kCylinder };
  Type type = Type::kBox;
  int body = -1;
  Eigen::Isometry3d X_body_shape = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();  // full extents, kBox
  double radius_m = 0.0;                                  // kSphere, kCylinder
  double length_m = 0.0;                                  // kCylinder, along the shape's z
  std::string name;
};

struct RobotModel {
  struct Body {
    std::string name;          // the URDF link that owns this body's frame
    int parent = -1;           // body index; -1 for the root
    int joint = -1;            // revolute joint index moving this body; -1 for root or fixed
    // Joint frame in the parent body's frame at zero joint angle; the body frame is this frame
    // rotated by q about `axis` (URDF convention).
    Eigen::Isometry3d X_parent_body = Eigen::Isometry3d::Identity();
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, in the body frame
    double mass_kg = 0.0;
    Eigen::Vector3d com_B = Eigen::Vector3d::Zero();           // CoM in the body frame
    Eigen::Matrix3d inertia_com_B = Eigen::Matrix3d::Zero();   // about the CoM, body axes
    std::vector<int> joint_path;  // revolute joints from the root to this body, root first
  };
  struct Joint {
    std::string name;
    int body = -1;
    double lower_rad = 0.0, upper_rad = 0.0;
    double velocity_limit_rad_s = 0.0;
    double effort_limit_nm = 0.0;
  };
  struct Frame {
    std::string name;  // every URDF link, merged or not
    int body = -1;
    Eigen::Isometry3d X_body_frame = Eigen::Isometry3d::Identity();
  };

  std::string source;             // file path (or "<string>") for error messages
  std::vector<Body> bodies;       // parents before children; bodies[0] is the floating root
  std::vector<Joint> joints;      // revolute joints in URDF declaration order
  std::vector<Frame> frames;
  std::vector<CollisionShape> collisions;
  std::vector<std::pair<std::string, double>> locked_joints;  // as given in the options
  double mass_kg = 0.0;

  int numJoints() const { return static_cast<int>(joints.size()); }
  int numVelocities() const { return 6 + numJoints(); }
  // Index or -1.
  int jointIndex(const std::string& name) const;
  int frameIndex(const std::string& name) const;
  int bodyIndex(const std::string& name) const;
  // Index; throws std::invalid_argument naming the model's source and the missing frame.
  int requireFrame(const std::string& name) const;
};

// Parses a URDF file. Throws std::runtime_error with a one-line message naming the file and
// the problem (missing file, malformed XML, no revolute joints, unsupported joint type, ...).
RobotModel loadRobotModel(const std::string& urdf_path, const RobotModelOptions& options = {});
RobotModel parseRobotModel(const std::string& urdf_xml, const std::string& source_name,
                           const RobotModelOptions& options = {});

}  // namespace stairlab
