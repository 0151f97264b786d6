#include "runner/experiment/ExperimentValidation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "runner/common/FileBytes.h"
#include "runner/common/Json.h"
#include "runner/experiment/FieldDomains.h"
#include "runner/experiment/HalfSitting.h"
#include "runner/experiment/SceneDerivation.h"
#include "stabilizer/ComHeightPlan.h"
#include "stabilizer/Kinematics.h"
#include "stabilizer/TreadSupport.h"
#include "stabilizer/VrpDcmPlan.h"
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
      if (info.domain.kind == Domain::Kind::FilePath && !isRegularFile(value))
        fail(sources, key, "cannot open '" + value + "' (expected " + info.doc + ")");
  });
  const ModelFacts& facts = modelFacts(c.robot.urdf, sources.of("robot.urdf"));
  visitLeaves(c, "", [&](const std::string& key, const auto& value, const FieldInfo& info) {
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<T, std::string>) {
      if (info.domain.kind == Domain::Kind::FrameName && !facts.frame_z0_W.count(value))
        fail(sources, key, "expected a frame (link) of " + c.robot.urdf + ", got '" + value + "'");
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      if (info.domain.kind == Domain::Kind::JointNames) {
        std::set<std::string> seen;
        for (const auto& joint : value) {
          if (!facts.joints.count(joint))
            fail(sources, key, "expected joints of " + c.robot.urdf + ", got '" + joint + "'");
          if (!seen.insert(joint).second) fail(sources, key, "expected each joint once, got '" + joint + "' twice");
        }
      }
    }
  });
  try {
    loadHalfSitting(*facts.model, c.robot.half_sitting);
    halfSittingAngles(c.robot.locked_joints, c.robot.half_sitting);
  } catch (const std::exception& e) {
    fail(sources, "robot.half_sitting", std::string("expected a posture of the model (") + e.what() + ")");
  }
}

// Whether the model stands at a plan's start at a CoM height (placeAtPlanStart, as a run begins).
// Answers are cached per model, posture, start footsteps and height: the points of a sweep that
// leave these alone ask once.
class StartPlacement {
 public:
  StartPlacement(const ExperimentConfig& c, const FootstepPlan& plan) : c_(c), plan_(plan) {
    key_ = c.robot.urdf + '\n' + c.robot.half_sitting + '\n';
    for (const auto& joint : c.robot.locked_joints) key_ += joint + ',';
    for (int i = 0; i < 2 && i < static_cast<int>(plan.contacts.size()); ++i) {
      const Eigen::Matrix4d pose = plan.contacts[i].pose_W.matrix();
      key_.append(reinterpret_cast<const char*>(pose.data()), sizeof(double) * 16);
      key_ += plan.contacts[i].foot == Foot::kLeft ? 'L' : 'R';
    }
  }

  bool stands(double com_height_m) const {
    if (plan_.contacts.size() < 2) return true;  // makeWalkingPlan gives two; nothing to place otherwise
    static std::mutex mutex;
    static std::map<std::string, bool> cache;
    std::string key = key_;
    key.append(reinterpret_cast<const char*>(&com_height_m), sizeof com_height_m);
    {
      const std::lock_guard<std::mutex> lock(mutex);
      if (const auto it = cache.find(key); it != cache.end()) return it->second;
    }
    const Posed& posed = posedModel();
    Configuration q(*posed.model);
    const bool converged = placeAtPlanStart(*posed.model, posed.half_sitting, plan_, com_height_m, q).converged;
    const std::lock_guard<std::mutex> lock(mutex);
    return cache.emplace(std::move(key), converged).first->second;
  }

  // The lowest height that stands when `failed` is below the first height that stands (searched
  // down from the straight legs' reach in 2 cm steps), else the highest (to 1 mm, rounded inwards;
  // NaN when not found). For messages only: a few dozen placements.
  std::pair<double, double> heightsThatStand(double failed) const {
    const double nan = std::nan("");
    const ModelFacts& facts = modelFacts(c_.robot.urdf, c_.robot.urdf);
    const auto sole = facts.frame_z0_W.find(c_.stabilizer.ik.ik_left_foot_frame);
    if (sole == facts.frame_z0_W.end()) return {nan, nan};
    const double reach = facts.com_z0_W - sole->second;
    double standing = nan;
    for (double h = std::floor(reach * 50.0) / 50.0; h > 0.0; h -= 0.02)
      if (stands(h)) {
        standing = h;
        break;
      }
    if (std::isnan(standing)) return {nan, nan};
    // Bisection to 0.01 mm between a height that stands and one that does not, then rounded to
    // 1 mm inwards: the same figure whichever height failed.
    const auto edge = [&](double yes, double no) {
      while (std::abs(yes - no) > 1e-5) {
        const double mid = 0.5 * (yes + no);
        (stands(mid) ? yes : no) = mid;
      }
      return yes;
    };
    const double lowest = failed < standing ? std::ceil(edge(standing, failed) * 1000.0) / 1000.0 : nan;
    const double highest = failed > standing ? std::floor(edge(standing, failed) * 1000.0) / 1000.0 : nan;
    return {lowest, highest};
  }

 private:
  struct Posed {
    std::shared_ptr<const RobotModel> model;
    Eigen::VectorXd half_sitting;
  };

  // The model as a run builds it (locked joints at half-sitting) and its half-sitting, per key.
  const Posed& posedModel() const {
    static std::mutex mutex;
    static std::map<std::string, std::unique_ptr<Posed>> cache;
    std::string key = c_.robot.urdf + '\n' + c_.robot.half_sitting + '\n';
    for (const auto& joint : c_.robot.locked_joints) key += joint + ',';
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = cache.find(key); it != cache.end()) return *it->second;
    auto posed = std::make_unique<Posed>();
    const auto locked = halfSittingAngles(c_.robot.locked_joints, c_.robot.half_sitting);
    posed->model = std::make_shared<const RobotModel>(loadRobotModel(c_.robot.urdf, RobotModelOptions{{}, locked}));
    posed->half_sitting = loadHalfSitting(*posed->model, c_.robot.half_sitting);
    return *cache.emplace(std::move(key), std::move(posed)).first->second;
  }

  const ExperimentConfig& c_;
  const FootstepPlan& plan_;
  std::string key_;
};

// A name is one printable line: it is a database key, a column of `runs` and a line of printouts.
void checkName(const std::string& name, const KeySources& sources) {
  const bool control = std::any_of(name.begin(), name.end(), [](char ch) {
    const auto byte = static_cast<unsigned char>(ch);
    return byte < 0x20 || byte == 0x7f;
  });
  if (name.empty() || control || name.find_first_not_of(' ') == std::string::npos)
    fail(sources, "name", "expected one printable line naming the experiment (no control characters, not blank), got " +
                              jsonString(name));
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
  FootstepPlan plan;
  try {
    plan = makeWalkingPlan(scene, g);
    makeComHeightPlan(plan, g.plan.com_height_m, g.com_lift);
  } catch (const std::invalid_argument& e) {
    fail(sources, "gait.footsteps", std::string("cannot build the footstep plan (") + e.what() + ")");
  }

  // The robot stands at the plan's start with that CoM height, as a run begins: bent legs reach
  // down only as far as the knee and ankle limits let them.
  const StartPlacement placement(c, plan);
  if (!placement.stands(g.plan.com_height_m)) {
    const auto [lowest, highest] = placement.heightsThatStand(g.plan.com_height_m);
    std::string range = "no height found";
    if (std::isfinite(lowest) && g.plan.com_height_m < lowest) range = "at least " + metres(lowest);
    else if (std::isfinite(highest) && g.plan.com_height_m > highest) range = "at most " + metres(highest);
    fail(sources, "gait.com_height_m",
         "expected a CoM height at which the model stands on the plan's first two footsteps (" + range +
             ", within the joint limits of " + c.robot.urdf + "), got " + jsonNumber(g.plan.com_height_m));
  }

  // The gait-placed push falls in a single support of the plan, and within the run.
  const StairPush& push = c.simulation.plant.stair_push;
  if (push.impulse_ns > 0.0) {
    if (firstStepStandingOn(plan, push.tread) == 0) {
      std::set<int> treads;
      for (int step = 1; step <= plan.numSteps(); ++step) treads.insert(plan.contacts[step].surface_id);
      std::string stood;
      for (const int t : treads) stood += (stood.empty() ? "" : ", ") + std::to_string(t);
      fail(sources, "simulation.plant.push_tread",
           "expected a tread some single support of the plan stands on (" + (stood.empty() ? "none" : stood) + "), got " +
               std::to_string(push.tread));
    }
    const double start = resolveStairPush(push, plan)->time_s;
    if (c.simulation.duration_s > 0.0 && !(start + push.duration_s <= c.simulation.duration_s))
      fail(sources, "simulation.duration_s",
           "expected a run that lasts past the gait-placed push (it ends at " + jsonNumber(start + push.duration_s) +
               " s), got " + jsonNumber(c.simulation.duration_s));
  }

  // The height-aware pattern plans its DCM over that footstep plan.
  if (g.pattern == "dcm_vrp") {
    try {
      makeVrpDcmPlan(plan, g.plan.com_height_m);
    } catch (const std::invalid_argument& e) {
      fail(sources, "gait.pattern", std::string("cannot plan the 3-D DCM over the footsteps (") + e.what() + ")");
    }
  }
}

void validateExperiment(ExperimentConfig& c, const KeySources& sources) {
  checkName(c.name, sources);
  checkDomains(c, "", [&](const std::string& key) { return sources.of(key); });
  c.derived = deriveFromScene(c, sources);
  checkNames(c, sources);
  checkRules(c, sources);
}

}  // namespace stairlab
