// `stairlab model [--urdf FILE] [--half-sitting FILE] [--json] [--engine bullet|mujoco]`: the robot
// model as the controller (or an engine) holds it: mass, joints, half-sitting, CoM, sole.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "runner/cli/Command.h"
#include "runner/common/DataRoot.h"
#include "runner/common/Json.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/sim/SimWorld.h"

namespace stairlab {
namespace {

struct ModelOptions {
  std::string urdf = defaultUrdfPath();
  std::string half_sitting = defaultHalfSittingPath();
  bool json = false;
  std::string engine;  // empty: the controller's model; "bullet" or "mujoco": mass and CoM as that engine holds them
};

int commandModel(const ModelOptions& o) {
  const std::string& urdf = o.urdf;
  const RobotModel model = loadRobotModel(urdf);
  for (const char* frame : {"l_sole", "r_sole"}) model.requireFrame(frame);
  const Eigen::VectorXd half_sitting = loadHalfSitting(model, o.half_sitting);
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
  double mass_kg = model.mass_kg;
  Eigen::Vector3d com = centerOfMass(data);
  if (!o.engine.empty()) {
    SceneConfig scene;
    scene.engine = o.engine;
    const std::unique_ptr<SimWorld> world = makeSimWorld(urdf, scene);
    Configuration q_sim(world->simModel());
    q_sim.joints_rad = half_sitting;
    world->setConfiguration(q_sim);
    mass_kg = world->engineMass_kg();
    com = world->engineCom_W();
  }
  JsonObject out;
  out.add("urdf", urdf)
      .add("mass_kg", mass_kg)
      .add("num_joints", model.numJoints())
      .add("joints", names)
      .add("half_sitting", posture)
      .add("com_half_sitting_m", Eigen::VectorXd(com))
      .add("sole", sole);
  if (o.json) {
    std::cout << out.str() << "\n";
  } else {
    std::printf("urdf                %s\nmass_kg             %.4f\nnum_joints          %d\n", urdf.c_str(), mass_kg,
                model.numJoints());
    std::printf("com_half_sitting_m  %.4f %.4f %.4f (root link frame)\n", com.x(), com.y(), com.z());
    std::printf("sole                half_length_m %.4f, half_width_m %.4f\njoints / half_sitting (rad)\n", half_length,
                half_width);
    for (int j = 0; j < model.numJoints(); ++j) std::printf("  %-14s % .4f\n", names[j].c_str(), half_sitting[j]);
  }
  return 0;
}

}  // namespace

Command registerModelCommand(CLI::App& app) {
  CLI::App* model = app.add_subcommand("model", "Print the robot model: mass, joints, half-sitting, CoM, sole");
  auto o = std::make_shared<ModelOptions>();
  model->add_option("--urdf", o->urdf, "robot URDF")->capture_default_str();
  model->add_option("--half-sitting", o->half_sitting, "half-sitting posture (YAML)")->capture_default_str();
  model->add_flag("--json", o->json, "print JSON");
  model->add_option("--engine", o->engine, "mass and CoM as this engine holds them (default: the controller's model)")
      ->check(CLI::IsMember({"bullet", "mujoco"}));
  return {model, [o] { return commandModel(*o); }};
}

}  // namespace stairlab
