#include "runner/experiment/ExperimentValidation.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include "runner/experiment/FieldDomains.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/experiment/SceneDerivation.h"
#include "stabilizer/ComHeightPlan.h"
#include "stabilizer/Kinematics.h"
#include "stabilizer/WalkingPlan.h"

namespace stairlab {
namespace {

[[noreturn]] void fail(const KeySources& sources, const std::string& key, const std::string& what) {
  throw YamlConfigError(sources.of(key) + ": key '" + key + "': " + what);
}

// A derived bound, to 4 significant digits (the values the user wrote are printed exactly).
std::string approx(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return text;
}

std::string metres(double value) { return approx(value) + " m"; }

// Frames, joints and files: the leaves whose domain needs the model or the file system.
void checkNames(ExperimentConfig& c, const KeySources& sources) {
  visitLeaves(c, "", [&](const std::string& key, const auto& value, const FieldInfo& info) {
    if constexpr (std::is_same_v<std::decay_t<decltype(value)>, std::string>)
      if (info.domain.kind == Domain::Kind::FilePath && !std::filesystem::is_regular_file(value))
        fail(sources, key, "cannot open '" + value + "' (expected " + info.doc + ")");
  });
  const ModelFacts& facts = modelFacts(c.robot.urdf, sources.of("robot.urdf"));
  visitLeaves(c, "", [&](const std::string& key, const auto& value, const FieldInfo& info) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, std::string>) {
      if (info.domain.kind == Domain::Kind::FrameName && !facts.frame_z0_W.count(value))
        fail(sources, key, "expected a frame (link) of " + c.robot.urdf + ", got '" + value + "'");
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      if (info.domain.kind == Domain::Kind::JointNames)
        for (const auto& joint : value)
          if (!facts.joints.count(joint))
            fail(sources, key, "expected joints of " + c.robot.urdf + ", got '" + joint + "'");
    }
  });
  try {
    loadHalfSitting(*facts.model, c.robot.half_sitting);
    halfSittingAngles(c.robot.locked_joints, c.robot.half_sitting);
  } catch (const std::exception& e) {
    fail(sources, "robot.half_sitting", std::string("expected a posture of the model (") + e.what() + ")");
  }
}

}  // namespace

const ModelFacts& modelFacts(const std::string& urdf_path, const std::string& source) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<ModelFacts>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  if (const auto it = cache.find(urdf_path); it != cache.end()) return *it->second;
  auto facts = std::make_unique<ModelFacts>();
  try {
    facts->model = std::make_shared<const RobotModel>(loadRobotModel(urdf_path));
  } catch (const std::exception& e) {
    throw YamlConfigError(source + ": key 'robot.urdf': expected a robot model (" + e.what() + ")");
  }
  const RobotModel& model = *facts->model;
  KinematicsData data(model);
  forwardKinematics(model, Configuration(model), data);
  facts->com_z0_W = centerOfMass(data).z();
  for (int f = 0; f < static_cast<int>(model.frames.size()); ++f)
    facts->frame_z0_W[model.frames[f].name] = framePose(model, data, f).translation().z();
  for (const auto& joint : model.joints) facts->joints.insert(joint.name);
  return *cache.emplace(urdf_path, std::move(facts)).first->second;
}

// The cross-field rules, each naming the key to change.
void checkRules(const ExperimentConfig& c, const KeySources& sources) {
  const GaitSection& g = c.gait;
  const SceneConfig& scene = c.scene;
  const bool stairs = g.footsteps == "stairs";

  // The stair plan needs a staircase.
  if (stairs && scene.num_steps < 1)
    fail(sources, "gait.footsteps", "expected 'flat' or 'stand' on a scene without stairs (scene.num_steps = 0), got stairs");

  // The swing apex clears the largest rise of a swing (two rises per swing with one foot per tread).
  // An apex set less specifically than the rise was derived from it (deriveFromScene): what is
  // left to refuse is an apex set as specifically as the rise, named.
  if (stairs) {
    const double rise = largestSwingRise(scene, g.plan);
    if (!(g.plan.swing_height_m > rise)) {
      fail(sources, "gait.swing_height_m",
           "expected a swing apex above the largest rise of a swing (" + metres(rise) + "), got " +
               jsonNumber(g.plan.swing_height_m));
    }
  }

  // The swing's takeoff and landing fit in its single support.
  if (!(g.swing.takeoff_duration_s + g.swing.landing_duration_s < g.plan.single_support_s)) {
    if (sources.rank("gait.single_support_s") > sources.rank("gait.takeoff_duration_s"))
      fail(sources, "gait.single_support_s",
           "expected a single support longer than takeoff_duration_s + landing_duration_s (" +
               jsonNumber(g.swing.takeoff_duration_s + g.swing.landing_duration_s) + " s), got " +
               jsonNumber(g.plan.single_support_s));
    fail(sources, "gait.takeoff_duration_s",
         "expected takeoff_duration_s + landing_duration_s < single_support_s (" +
             jsonNumber(g.plan.single_support_s) + " s), got " + jsonNumber(g.swing.takeoff_duration_s) + " + " +
             jsonNumber(g.swing.landing_duration_s));
  }

  // The control period is a whole number of physics steps.
  const double physics_steps = c.simulation.control_period_s * scene.physics_rate_hz;
  if (!(physics_steps >= 1 - 1e-9 && std::abs(physics_steps - std::round(physics_steps)) < 1e-6))
    fail(sources, "simulation.control_period_s",
         "expected a period in (0, 0.1] s that is a whole number of physics steps (1 / scene.physics_rate_hz = " +
             jsonNumber(1.0 / scene.physics_rate_hz) + " s), got " + jsonNumber(c.simulation.control_period_s));

  // MuJoCo: contacts it resolves (time constant of two physics steps or more).
  if (scene.engine == "mujoco") {
    if (scene.mujoco_contact_time_constant_s < 2.0 / scene.physics_rate_hz - 1e-12)
      fail(sources, "scene.mujoco_contact_time_constant_s",
           "expected at least two physics steps (2 / scene.physics_rate_hz = " + jsonNumber(2.0 / scene.physics_rate_hz) +
               " s), got " + jsonNumber(scene.mujoco_contact_time_constant_s));
  }

  const ModelFacts& facts = modelFacts(c.robot.urdf, sources.of("robot.urdf"));

  // The CoM height is one the legs reach: below the CoM's height above the soles, legs straight.
  const auto sole = facts.frame_z0_W.find(c.stabilizer.ik.ik_left_foot_frame);
  if (sole != facts.frame_z0_W.end()) {
    const double reach = facts.com_z0_W - sole->second;
    if (!(g.plan.com_height_m < reach))
      fail(sources, "gait.com_height_m",
           "expected a CoM height the legs reach: below " + metres(reach) +
               " (the model's CoM above its soles with straight legs), got " + jsonNumber(g.plan.com_height_m));
  }

  // Each foot in double support can carry p_min: two of them stay below the robot's weight.
  const double weight_n = facts.model->mass_kg * kGravity_mps2;
  if (!(2.0 * c.stabilizer.wrench.min_pressure_n < weight_n))
    fail(sources, "stabilizer.wrench.min_pressure_n",
         "expected a minimum foot pressure below half the robot's weight (" + approx(0.5 * weight_n) +
             " N), got " + jsonNumber(c.stabilizer.wrench.min_pressure_n));

  // The plan and its CoM height profile build (the rules above are what their builders check).
  try {
    const FootstepPlan plan = makeWalkingPlan(scene, g);
    makeComHeightPlan(plan, g.plan.com_height_m, g.com_lift);
  } catch (const std::invalid_argument& e) {
    fail(sources, "gait.footsteps", std::string("cannot build the footstep plan (") + e.what() + ")");
  }
}

void validateExperiment(ExperimentConfig& c, const KeySources& sources) {
  checkDomains(c, "", [&](const std::string& key) { return sources.of(key); });
  c.derived = deriveFromScene(c, sources);
  checkNames(c, sources);
  checkRules(c, sources);
}

}  // namespace stairlab
