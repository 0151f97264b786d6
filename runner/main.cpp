// stairlab: offline experiments on the HRP-4 stair-climbing stabilizer of Caron et al. (ICRA 2019).
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "runner/BulletWorld.h"
#include "runner/HalfSitting.h"
#include "runner/Json.h"
#include "runner/Stand.h"
#include "runner/YamlConfig.h"

namespace stairlab {
namespace {

SceneConfig loadScene(const std::string& path) {
  SceneConfig scene;
  readYaml(loadYamlFile(path), scene, path, "scene");
  validate(scene, path);
  return scene;
}

int commandModel(const std::string& urdf, const std::string& half_sitting_path, bool json) {
  const RobotModel model = loadRobotModel(urdf);
  for (const char* frame : {"l_sole", "r_sole"}) model.requireFrame(frame);
  const Eigen::VectorXd half_sitting = loadHalfSitting(model, half_sitting_path);
  Configuration q(model);
  q.joints_rad = half_sitting;
  KinematicsData data(model);
  forwardKinematics(model, q, data);
  std::vector<std::string> names;
  JsonObject posture;
  for (const auto& joint : model.joints) names.push_back(joint.name);
  for (int j = 0; j < model.numJoints(); ++j) posture.add(model.joints[j].name, half_sitting[j]);
  double half_length = 0.0, half_width = 0.0;
  for (const auto& c : model.collisions)
    if (c.type == CollisionShape::Type::kBox && model.bodies[c.body].name == model.bodies[model.frames[model.requireFrame("l_sole")].body].name) {
      half_length = 0.5 * c.box_size_m.x();
      half_width = 0.5 * c.box_size_m.y();
    }
  JsonObject sole;
  sole.add("half_length_m", half_length).add("half_width_m", half_width);
  JsonObject out;
  out.add("urdf", urdf)
      .add("mass_kg", model.mass_kg)
      .add("num_joints", model.numJoints())
      .add("joints", names)
      .add("half_sitting", posture)
      .add("com_half_sitting_m", Eigen::VectorXd(centerOfMass(data)))
      .add("sole", sole);
  if (json) {
    std::cout << out.str() << "\n";
  } else {
    std::printf("urdf                %s\nmass_kg             %.4f\nnum_joints          %d\n", urdf.c_str(), model.mass_kg,
                model.numJoints());
    std::printf("com_half_sitting_m  %.4f %.4f %.4f (root link frame)\n", centerOfMass(data).x(), centerOfMass(data).y(),
                centerOfMass(data).z());
    std::printf("sole                half_length_m %.4f, half_width_m %.4f\njoints / half_sitting (rad)\n", half_length,
                half_width);
    for (int j = 0; j < model.numJoints(); ++j) std::printf("  %-14s % .4f\n", names[j].c_str(), half_sitting[j]);
  }
  return 0;
}

int commandStand(const std::string& urdf, const std::string& half_sitting_path, const std::string& scene_path,
                 double duration_s, bool json, const std::string& out_path) {
  const SceneConfig scene = loadScene(scene_path);
  const RobotModel model = loadRobotModel(urdf);
  const Configuration q0 = halfSittingOnGround(model, loadHalfSitting(model, half_sitting_path));
  BulletWorld world(urdf, scene);
  const StandResult r = runStand(world, q0, duration_s);
  JsonObject out;
  out.add("scene", scene_path).add("urdf", urdf);
  const std::string text = r.toJson().str();
  if (json) {
    std::cout << text << "\n";
  } else {
    std::printf("stand on %s for %.1f s\n", scene_path.c_str(), r.duration_s);
    std::printf("  base_drift_m            %.6f\n  base_tilt_rad           %.6f\n", r.base_drift_m, r.base_tilt_rad);
    std::printf("  force_ratio             %.5f (manifolds %.5f)\n", r.force_ratio, r.truth_force_ratio);
    std::printf("  cop_left_m              % .5f % .5f\n  cop_right_m             % .5f % .5f\n", r.cop_left_m.x(),
                r.cop_left_m.y(), r.cop_right_m.x(), r.cop_right_m.y());
    std::printf("  foot_slip_max_m         %.6f\n", r.foot_slip_max_m);
    std::printf("  sensor_force_error_max_n %.5f, sensor_cop_error_max_m %.6f\n", r.sensor_force_error_max_n,
                r.sensor_cop_error_max_m);
    std::printf("  physics_step_median_us  %.1f\n  realtime_factor         %.2f\n  wall_time_s             %.2f\n",
                r.physics_step_median_us, r.realtime_factor, r.wall_time_s);
  }
  if (!out_path.empty()) {
    writeFileAtomically(out_path, text + "\n");
    if (!json) std::printf("wrote %s\n", out_path.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace stairlab

int main(int argc, char** argv) {
  using namespace stairlab;
  CLI::App app{"stairlab: Bullet experiments on the HRP-4 stair-climbing stabilizer of Caron et al. (ICRA 2019)"};
  app.require_subcommand(1);
  std::string urdf = defaultUrdfPath();
  std::string half_sitting = defaultHalfSittingPath();

  CLI::App* model = app.add_subcommand("model", "Print the robot model: mass, joints, half-sitting, CoM, sole");
  bool model_json = false;
  model->add_option("--urdf", urdf, "robot URDF")->capture_default_str();
  model->add_option("--half-sitting", half_sitting, "half-sitting posture (YAML)")->capture_default_str();
  model->add_flag("--json", model_json, "print JSON");

  CLI::App* stand = app.add_subcommand("stand", "Hold half-sitting on a scene with the position servos; report drift, forces, CoPs, speed");
  std::string scene = std::string(STAIRLAB_SOURCE_DIR) + "/assets/scenes/flat.yaml";
  double duration_s = 10.0;
  bool stand_json = false;
  std::string out_path;
  stand->add_option("--scene", scene, "scene file (YAML)")->capture_default_str();
  stand->add_option("--duration", duration_s, "simulated time in s")->capture_default_str()->check(CLI::PositiveNumber);
  stand->add_option("--urdf", urdf, "robot URDF")->capture_default_str();
  stand->add_option("--half-sitting", half_sitting, "half-sitting posture (YAML)")->capture_default_str();
  stand->add_option("--out", out_path, "also write the result as JSON to this file");
  stand->add_flag("--json", stand_json, "print JSON");

  CLI11_PARSE(app, argc, argv);
  try {
    if (model->parsed()) return commandModel(urdf, half_sitting, model_json);
    if (stand->parsed()) return commandStand(urdf, half_sitting, scene, duration_s, stand_json, out_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return 2;
  }
  return 1;
}
