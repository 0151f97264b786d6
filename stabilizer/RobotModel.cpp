#include "stabilizer/RobotModel.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <Eigen/Eigenvalues>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

namespace stairlab {
namespace {

// Captures urdfdom's console messages so that a failure becomes one line of our own.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    if (first_error.empty()) first_error = text;
    const size_t at = text.find("Link [");
    if (link.empty() && at != std::string::npos) link = text.substr(at + 6, text.find(']', at) - at - 6);
  }
  std::string first_error;
  std::string link;  // the link an error names ("... for Link [shin]"), if any
};

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y,
                                  pose.rotation.z).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

// HRP-4's URDF is 22 kB; a robot file is read only up to this size.
constexpr size_t kMaxUrdfBytes = size_t{64} << 20;

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw std::runtime_error(source + ": " + what);
}

// Offset of the first byte of `text` that is not part of well-formed UTF-8 (overlong forms and
// surrogates included), or npos. TinyXML 2.6 (under urdfdom) skips a multi-byte character by its
// lead byte's length, so a lead byte near the end of the text made it read past the buffer
// (fuzz/regressions/fuzz_urdf/): such text never reaches it.
size_t firstNonUtf8Byte(const std::string& text) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = b[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    size_t length = 0;
    unsigned char low = 0x80, high = 0xbf;  // the second byte's range (RFC 3629, section 4)
    if (c >= 0xc2 && c <= 0xdf) {
      length = 2;
    } else if (c >= 0xe0 && c <= 0xef) {
      length = 3;
      if (c == 0xe0) low = 0xa0;
      if (c == 0xed) high = 0x9f;
    } else if (c >= 0xf0 && c <= 0xf4) {
      length = 4;
      if (c == 0xf0) low = 0x90;
      if (c == 0xf4) high = 0x8f;
    } else {
      return i;
    }
    if (n - i < length || b[i + 1] < low || b[i + 1] > high) return i;
    for (size_t k = 2; k < length; ++k)
      if (b[i + k] < 0x80 || b[i + k] > 0xbf) return i;
    i += length;
  }
  return std::string::npos;
}

// Joint names in the order the file declares them (urdfdom keeps them in a sorted map).
std::vector<std::string> declaredJointOrder(const std::string& xml) {
  std::vector<std::string> names;
  for (size_t pos = xml.find("<joint"); pos != std::string::npos; pos = xml.find("<joint", pos + 1)) {
    const size_t end = xml.find('>', pos);
    const size_t name_at = xml.find("name=", pos);
    // The text may end inside a tag after the root element (TinyXML ignores it): skip, never read past it.
    if (name_at == std::string::npos || name_at > end || name_at + 6 > xml.size()) continue;
    const char quote = xml[name_at + 5];
    const size_t close = xml.find(quote, name_at + 6);
    if (close == std::string::npos) continue;
    names.push_back(xml.substr(name_at + 6, close - name_at - 6));
  }
  return names;
}

std::string numberText(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// A link's mass must be finite and >= 0, and a massive link's inertia symmetric positive definite:
// a negative or NaN mass is otherwise dropped (the robot then falls as if for real) and a
// singular inertia makes the physics diverge.
void checkInertial(const std::string& source, const std::string& link, double mass, const Eigen::Matrix3d& inertia) {
  if (!std::isfinite(mass) || mass < 0.0)
    fail(source, "link '" + link + "': mass " + numberText(mass) + " kg (expected a finite mass >= 0)");
  if (mass == 0.0) return;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia, Eigen::EigenvaluesOnly);
  if (!inertia.allFinite() || eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0)) {
    std::string values;
    for (double v : {inertia(0, 0), inertia(1, 1), inertia(2, 2), inertia(0, 1), inertia(0, 2), inertia(1, 2)})
      values += (values.empty() ? "" : ", ") + numberText(v);
    fail(source, "link '" + link + "': inertia (ixx, iyy, izz, ixy, ixz, iyz) = (" + values +
                     ") kg m^2 is not positive definite (expected a symmetric positive definite matrix for mass " +
                     numberText(mass) + " kg)");
  }
}

void addInertia(RobotModel::Body& body, double mass, const Eigen::Vector3d& com,
                const Eigen::Matrix3d& inertia) {
  if (mass <= 0.0) return;
  const double total = body.mass_kg + mass;
  const Eigen::Vector3d c = (body.mass_kg * body.com_B + mass * com) / total;
  auto shifted = [&c](double m, const Eigen::Vector3d& p, const Eigen::Matrix3d& I) {
    const Eigen::Vector3d d = p - c;
    return Eigen::Matrix3d(I + m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  body.inertia_com_B = shifted(body.mass_kg, body.com_B, body.inertia_com_B) + shifted(mass, com, inertia);
  body.com_B = c;
  body.mass_kg = total;
}

}  // namespace

int RobotModel::jointIndex(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::frameIndex(const std::string& name) const {
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::bodyIndex(const std::string& name) const {
  for (size_t i = 0; i < bodies.size(); ++i)
    if (bodies[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::requireFrame(const std::string& name) const {
  const int index = frameIndex(name);
  if (index < 0) throw std::invalid_argument(source + ": missing frame (link) '" + name + "'");
  return index;
}

RobotModel loadRobotModel(const std::string& urdf_path, const RobotModelOptions& options) {
  std::ifstream file(urdf_path, std::ios::binary);
  if (!file) fail(urdf_path, "cannot open robot file (expected a URDF path)");
  // At most kMaxUrdfBytes, read in chunks: /dev/zero or a huge file is refused, not read whole.
  std::string text;
  char chunk[65536];
  while (file && text.size() <= kMaxUrdfBytes) {
    file.read(chunk, sizeof chunk);
    text.append(chunk, static_cast<size_t>(file.gcount()));
  }
  if (text.size() > kMaxUrdfBytes)
    fail(urdf_path, "more than " + std::to_string(kMaxUrdfBytes >> 20) + " MiB (expected a URDF file of at most that)");
  return parseRobotModel(text, urdf_path, options);
}

RobotModel parseRobotModel(const std::string& urdf_xml, const std::string& source_name,
                           const RobotModelOptions& options) {
  if (const size_t at = firstNonUtf8Byte(urdf_xml); at != std::string::npos)
    fail(source_name, "malformed URDF (byte " + std::to_string(at) + " is not UTF-8 text)");
  CaptureHandler capture;
  console_bridge::useOutputHandler(&capture);
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(urdf_xml);
  console_bridge::restorePreviousOutputHandler();
  if (!urdf) {
    std::string reason = capture.first_error.empty() ? "unknown parse error" : capture.first_error;
    std::replace(reason.begin(), reason.end(), '\n', ' ');
    fail(source_name, "malformed URDF (" + reason + ")");
  }
  // urdfdom logs some errors and goes on: an unparsable <inertial> (mass "nan") becomes no mass.
  if (!capture.first_error.empty()) {
    std::string reason = capture.first_error;
    std::replace(reason.begin(), reason.end(), '\n', ' ');
    fail(source_name, (capture.link.empty() ? "" : "link '" + capture.link + "': ") + "malformed URDF (" + reason + ")");
  }
  const urdf::LinkConstSharedPtr root = urdf->getRoot();
  if (!root) fail(source_name, "URDF has no root link");

  RobotModel model;
  model.source = source_name;
  const std::vector<std::string> order = declaredJointOrder(urdf_xml);
  auto declared = [&order](const std::string& name) {
    return static_cast<size_t>(std::find(order.begin(), order.end(), name) - order.begin());
  };

  auto lockedAngle = [&](const std::string& name) -> const double* {
    for (const auto& [locked, angle] : options.locked_joints)
      if (locked == name) return &angle;
    return nullptr;
  };
  for (const auto& [locked, angle] : options.locked_joints) {
    const auto it = urdf->joints_.find(locked);
    if (it == urdf->joints_.end() || (it->second->type != urdf::Joint::REVOLUTE && it->second->type != urdf::Joint::CONTINUOUS))
      fail(source_name, "locked joint '" + locked + "' is not a revolute joint of the model");
  }
  model.locked_joints = options.locked_joints;

  // Revolute joints numbered in declaration order.
  std::vector<urdf::JointConstSharedPtr> revolute;
  for (const auto& [name, joint] : urdf->joints_) {
    if (lockedAngle(name)) continue;
    switch (joint->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        revolute.push_back(joint);
        break;
      case urdf::Joint::FIXED:
        break;
      default:
        fail(source_name, "joint '" + name + "' has an unsupported type (expected revolute, continuous or fixed)");
    }
  }
  std::sort(revolute.begin(), revolute.end(),
            [&](const auto& a, const auto& b) { return declared(a->name) < declared(b->name); });
  if (revolute.empty()) fail(source_name, "URDF has no revolute joints");
  for (const auto& joint : revolute) {
    RobotModel::Joint j;
    j.name = joint->name;
    if (joint->type == urdf::Joint::REVOLUTE) {
      if (!joint->limits) fail(source_name, "joint '" + joint->name + "' has no <limit>");
      j.lower_rad = joint->limits->lower;
      j.upper_rad = joint->limits->upper;
      // urdfdom takes any two numbers: swapped limits would reach the IK and the servos as an
      // empty range, and the run would blame the half-sitting posture.
      if (!(j.lower_rad <= j.upper_rad))
        fail(source_name, "joint '" + joint->name + "': <limit> lower " + numberText(j.lower_rad) + " > upper " +
                              numberText(j.upper_rad) + " rad (expected lower <= upper)");
    } else {
      j.lower_rad = -1e10;
      j.upper_rad = 1e10;
    }
    if (joint->limits) {
      j.velocity_limit_rad_s = joint->limits->velocity;
      j.effort_limit_nm = joint->limits->effort;
      // A negative effort bound makes the servos' torque clamp an empty interval.
      for (const auto& [what, value, unit] : {std::tuple{"velocity", j.velocity_limit_rad_s, "rad/s"},
                                              std::tuple{"effort", j.effort_limit_nm, "N m"}})
        if (!(value >= 0.0))
          fail(source_name, "joint '" + joint->name + "': <limit> " + what + " " + numberText(value) + " " + unit +
                                " (expected a number >= 0)");
    }
    model.joints.push_back(j);
  }

  // Depth-first walk, children in declaration order; fixed joints merge into the parent body.
  std::function<void(const urdf::LinkConstSharedPtr&, int, const Eigen::Isometry3d&)> visit =
      [&](const urdf::LinkConstSharedPtr& link, int body, const Eigen::Isometry3d& X_body_link) {
        model.frames.push_back({link->name, body, X_body_link});
        if (link->inertial) {
          const Eigen::Isometry3d X_body_inertial = X_body_link * toIsometry(link->inertial->origin);
          Eigen::Matrix3d I;
          const auto& in = *link->inertial;
          I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
          checkInertial(source_name, link->name, in.mass, I);
          const Eigen::Matrix3d R = X_body_inertial.linear();
          addInertia(model.bodies[body], in.mass, X_body_inertial.translation(), R * I * R.transpose());
        }
        for (const auto& collision : link->collision_array) {
          if (!collision || !collision->geometry) continue;
          CollisionShape shape;
          shape.body = body;
          shape.name = link->name + (collision->name.empty() ? "" : "/" + collision->name);
          shape.X_body_shape = X_body_link * toIsometry(collision->origin);
          switch (collision->geometry->type) {
            case urdf::Geometry::BOX: {
              const auto& box = static_cast<const urdf::Box&>(*collision->geometry);
              shape.type = CollisionShape::Type::kBox;
              shape.box_size_m = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
              break;
            }
            case urdf::Geometry::SPHERE:
              shape.type = CollisionShape::Type::kSphere;
              shape.radius_m = static_cast<const urdf::Sphere&>(*collision->geometry).radius;
              break;
            case urdf::Geometry::CYLINDER: {
              const auto& cylinder = static_cast<const urdf::Cylinder&>(*collision->geometry);
              shape.type = CollisionShape::Type::kCylinder;
              shape.radius_m = cylinder.radius;
              shape.length_m = cylinder.length;
              break;
            }
            default:
              fail(source_name, "link '" + link->name + "' has a mesh collision (expected box, sphere or cylinder)");
          }
          model.collisions.push_back(shape);
        }
        std::vector<urdf::JointSharedPtr> child_joints = link->child_joints;
        std::sort(child_joints.begin(), child_joints.end(),
                  [&](const auto& a, const auto& b) { return declared(a->name) < declared(b->name); });
        for (const auto& joint : child_joints) {
          const urdf::LinkConstSharedPtr child = urdf->getLink(joint->child_link_name);
          Eigen::Isometry3d X_body_joint = X_body_link * toIsometry(joint->parent_to_joint_origin_transform);
          if (const double* angle = lockedAngle(joint->name)) {
            X_body_joint.rotate(Eigen::AngleAxisd(*angle, Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z).normalized()));
            visit(child, body, X_body_joint);
            continue;
          }
          const bool keep = std::find(options.keep_fixed_links.begin(), options.keep_fixed_links.end(),
                                      child->name) != options.keep_fixed_links.end();
          if (joint->type == urdf::Joint::FIXED && !keep) {
            visit(child, body, X_body_joint);
            continue;
          }
          RobotModel::Body b;
          b.name = child->name;
          b.parent = body;
          b.X_parent_body = X_body_joint;
          b.joint_path = model.bodies[body].joint_path;
          if (joint->type != urdf::Joint::FIXED) {
            b.joint = model.jointIndex(joint->name);
            const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
            if (axis.norm() < 1e-9) fail(source_name, "joint '" + joint->name + "' has a zero axis");
            b.axis = axis.normalized();
            b.joint_path.push_back(b.joint);
            model.joints[b.joint].body = static_cast<int>(model.bodies.size());
          }
          model.bodies.push_back(b);
          visit(child, static_cast<int>(model.bodies.size()) - 1, Eigen::Isometry3d::Identity());
        }
      };
  RobotModel::Body root_body;
  root_body.name = root->name;
  model.bodies.push_back(root_body);
  visit(root, 0, Eigen::Isometry3d::Identity());
  for (const auto& body : model.bodies) model.mass_kg += body.mass_kg;
  if (model.mass_kg <= 0.0) fail(source_name, "URDF has no mass (expected <inertial> on links)");
  return model;
}

}  // namespace stairlab
