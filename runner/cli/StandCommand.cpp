// `stairlab stand [--scene FILE] [--duration S] [--out FILE] [--json] [--engine bullet|mujoco]`: hold
// half-sitting on a scene with the position servos; report drift, forces, CoPs and speed.
#include <cstdio>
#include <memory>
#include <string>

#include "runner/cli/Command.h"
#include "runner/common/CommandLineNumber.h"
#include "runner/common/DataRoot.h"
#include "runner/common/OutputFields.h"
#include "runner/common/OutputFile.h"
#include "runner/experiment/FieldDomains.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/experiment/YamlConfig.h"
#include "runner/sim/SimWorld.h"
#include "runner/sim/Stand.h"

namespace stairlab {
namespace {

constexpr double kMaxStandDuration_s = 3600.0;  // an hour of simulated standing: beyond, a typo

struct StandOptions {
  std::string urdf = defaultUrdfPath();
  std::string half_sitting = defaultHalfSittingPath();
  std::string scene = dataPath("assets/scenes/flat.yaml");
  double duration_s = 10.0;
  bool json = false;
  std::string out_path;
  std::string engine;  // empty: the scene's scene.engine
};

SceneConfig loadScene(const std::string& path) {
  SceneConfig scene;
  readYaml(loadYamlFile(path, "scene"), scene, path, "scene");
  checkDomains(scene, "scene", [&](const std::string&) { return path; });
  return scene;
}

int commandStand(const StandOptions& o) {
  requireInRange("--duration", o.duration_s, positive(kMaxStandDuration_s), "s");
  requireFilePath("--out", o.out_path);
  SceneConfig scene = loadScene(o.scene);
  if (!o.engine.empty()) scene.engine = o.engine;
  const RobotModel model = loadRobotModel(o.urdf);
  const Configuration q0 = halfSittingOnGround(model, loadHalfSitting(model, o.half_sitting));
  const std::unique_ptr<SimWorld> world = makeSimWorld(o.urdf, scene);
  const StandResult r = runStand(*world, q0, o.duration_s);
  const std::string text = r.toJson().str();
  std::FILE* printout = printoutStream({o.out_path});
  if (o.json) {
    std::fprintf(printout, "%s\n", text.c_str());
  } else {
    std::fprintf(printout, "stand on %s\n%s", o.scene.c_str(), fieldsText(r).c_str());
  }
  if (!o.out_path.empty()) {
    writeOutputFile(o.out_path, text + "\n");
    if (!o.json && !isStdoutPath(o.out_path)) std::printf("wrote %s\n", o.out_path.c_str());
  }
  return 0;
}

}  // namespace

Command registerStandCommand(CLI::App& app) {
  CLI::App* stand = app.add_subcommand("stand", "Hold half-sitting on a scene with the position servos; report drift, forces, CoPs, speed");
  auto o = std::make_shared<StandOptions>();
  stand->add_option("--scene", o->scene, "scene file (YAML)")->capture_default_str();
  stand->add_option("--duration", o->duration_s, "simulated time in s")->capture_default_str();
  stand->add_option("--urdf", o->urdf, "robot URDF")->capture_default_str();
  stand->add_option("--half-sitting", o->half_sitting, "half-sitting posture (YAML)")->capture_default_str();
  stand->add_option("--out", o->out_path, "also write the result as JSON to this file");
  stand->add_flag("--json", o->json, "print JSON");
  stand->add_option("--engine", o->engine, "physics engine (default: the scene's scene.engine)")->check(CLI::IsMember({"bullet", "mujoco"}));
  return {stand, [o] { return commandStand(*o); }};
}

}  // namespace stairlab
