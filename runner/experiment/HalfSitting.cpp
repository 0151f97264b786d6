#include "runner/experiment/HalfSitting.h"
#include "runner/common/DataRoot.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "runner/experiment/YamlConfig.h"

namespace stairlab {

Eigen::VectorXd loadHalfSitting(const RobotModel& model, const std::string& yaml_path) {
  const YAML::Node node = loadYamlFile(yaml_path);
  if (!node.IsMap()) throw YamlConfigError(yaml_path + ": expected a map of joint name to angle in rad");
  Eigen::VectorXd q = Eigen::VectorXd::Constant(model.numJoints(), std::nan(""));
  for (const auto& item : node) {
    const std::string name = item.first.as<std::string>();
    const int j = model.jointIndex(name);
    bool locked = false;
    for (const auto& entry : model.locked_joints) locked = locked || entry.first == name;
    if (j < 0 && locked) continue;
    if (j < 0) throw YamlConfigError(yaml_path + ": unknown joint '" + name + "' (expected a joint of " + model.source + ")");
    double value = 0.0;
    yaml_detail::parseScalar(item.second, value, yaml_path, name);
    const auto& joint = model.joints[j];
    if (value < joint.lower_rad || value > joint.upper_rad)
      throw YamlConfigError(yaml_path + ": key '" + name + "': expected an angle in [" + std::to_string(joint.lower_rad) +
                            ", " + std::to_string(joint.upper_rad) + "] rad");
    q[j] = value;
  }
  for (int j = 0; j < model.numJoints(); ++j)
    if (std::isnan(q[j])) throw YamlConfigError(yaml_path + ": missing joint '" + model.joints[j].name + "'");
  return q;
}

Configuration halfSittingOnGround(const RobotModel& model, const Eigen::VectorXd& half_sitting, double x_m) {
  Configuration q(model);
  q.joints_rad = half_sitting;
  KinematicsData data(model);
  forwardKinematics(model, q, data);
  const Eigen::Vector3d left = framePose(model, data, model.requireFrame("l_sole")).translation();
  const Eigen::Vector3d right = framePose(model, data, model.requireFrame("r_sole")).translation();
  const Eigen::Vector3d mid = 0.5 * (left + right);
  q.base_position_W = Eigen::Vector3d(x_m - mid.x(), -mid.y(), -std::min(left.z(), right.z()));
  return q;
}

StanceResult placeAtPlanStart(const RobotModel& model, const Eigen::VectorXd& half_sitting, const FootstepPlan& plan,
                              double com_height_m, Configuration& q) {
  q = halfSittingOnGround(model, half_sitting);
  const Contact& first = plan.contacts[0];
  const Contact& second = plan.contacts[1];
  const int lsole = model.requireFrame("l_sole"), rsole = model.requireFrame("r_sole");
  const Contact& left0 = first.foot == Foot::kLeft ? first : second;
  const Contact& right0 = first.foot == Foot::kLeft ? second : first;
  const Eigen::Vector3d mid = 0.5 * (left0.pose_W.translation() + right0.pose_W.translation());
  q.base_position_W.head<2>() += mid.head<2>();
  return solveStance(model, {{lsole, left0.pose_W}, {rsole, right0.pose_W}}, mid.head<2>(), q, 200, mid.z() + com_height_m);
}

std::vector<std::pair<std::string, double>> halfSittingAngles(const std::vector<std::string>& joints,
                                                              const std::string& yaml_path) {
  std::vector<std::pair<std::string, double>> angles;
  if (joints.empty()) return angles;
  const YAML::Node node = loadYamlFile(yaml_path);
  for (const auto& name : joints) {
    if (!node.IsMap() || !node[name]) throw YamlConfigError(yaml_path + ": missing joint '" + name + "' (locked at half-sitting)");
    double value = 0.0;
    yaml_detail::parseScalar(node[name], value, yaml_path, name);
    angles.emplace_back(name, value);
  }
  return angles;
}

std::string defaultUrdfPath() { return dataPath("assets/hrp4/hrp4.urdf"); }
std::string defaultHalfSittingPath() { return dataPath("assets/hrp4/half_sitting.yaml"); }

}  // namespace stairlab
