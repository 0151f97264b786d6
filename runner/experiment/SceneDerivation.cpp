#include "runner/experiment/SceneDerivation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <type_traits>

#include "runner/common/Json.h"
#include "runner/config/ConvergedPhysicsRate.h"
#include "runner/experiment/FieldDomains.h"
#include "stabilizer/FootstepPlan.h"

namespace stairlab {
namespace {

constexpr double kOneFootPerTreadSingleSupport_s = 2.0;
constexpr double kHighRise_m = 0.185;  // the paper's rise
constexpr double kHighRiseChestPitch_rad = 0.3;  // the paper's 0.2 rad on stairs, leaning further

std::string metres(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g m", value);
  return text;
}

// Whether `key` takes its value from the scene: unset, or set less specifically than the most
// specific of the scene keys it depends on.
bool derives(const KeySources& sources, const std::string& key, std::initializer_list<const char*> inputs) {
  if (!sources.userSet(key)) return true;
  int input_rank = 0;
  for (const char* input : inputs) input_rank = std::max(input_rank, sources.rank(input));
  return input_rank > sources.rank(key);
}

// The physics rate of the engine and plant (ConvergedPhysicsRate.h) when no file or override set
// it, raised to the next whole number of physics steps per control period if it is not one.
void derivePhysicsRate(ExperimentConfig& c, const KeySources& sources, std::vector<std::string>& lines) {
  const ConvergedPhysicsRate* row = convergedPhysicsRate(c.scene.engine, c.simulation.plant);
  if (row == nullptr || sources.userSet("scene.physics_rate_hz")) return;
  const double period_s = c.simulation.control_period_s;
  const double steps = std::max(1.0, std::ceil(row->rate_hz * period_s - 1e-6));
  const double rate_hz = std::abs(row->rate_hz * period_s - steps) < 1e-6 ? row->rate_hz : steps / period_s;
  bool in_domain = true;  // else the rules refuse the control period, as for a rate set by hand
  visitFields(c.scene, [&](const char* key, auto& field, const FieldInfo& info) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>)
      if (std::string(key) == "physics_rate_hz") in_domain = domainViolation(rate_hz, info).empty();
  });
  if (!in_domain || rate_hz == c.scene.physics_rate_hz) return;
  std::string why = row->measured;
  if (rate_hz != row->rate_hz)
    why += ", " + jsonNumber(row->rate_hz) + " Hz raised to " + jsonNumber(steps) +
           " physics steps per simulation.control_period_s = " + jsonNumber(period_s) + " s";
  const PlantConfig& plant = c.simulation.plant;
  const std::string plant_keys = std::string("simulation.plant.model = ") + toString(plant.model) +
                                 (plant.model == PlantModel::kRealistic && !plant.ankle.ankle_flexibility
                                      ? ", simulation.plant.ankle.ankle_flexibility = false"
                                      : "");
  lines.push_back("scene.physics_rate_hz = " + jsonNumber(rate_hz) + " Hz (derived from scene.engine = " + c.scene.engine +
                  " and " + plant_keys + ": " + why + "; was " + jsonNumber(c.scene.physics_rate_hz) +
                  " Hz; set scene.physics_rate_hz to choose)");
  c.scene.physics_rate_hz = rate_hz;
}

}  // namespace

bool derivationInput(const std::string& key) {
  for (const char* k : {"scene.engine", "simulation.plant.model", "simulation.plant.ankle.ankle_flexibility",
                        "simulation.control_period_s", "scene.physics_rate_hz",
                        "scene.step_height_m", "scene.num_steps", "gait.stair_mode", "gait.footsteps", "gait.swing_height_m",
                        "gait.single_support_s", "gait.com_lift_before_s", "gait.com_lift_after_s", "gait.com_height_m",
                        "gait.tread_setback_m", "gait.trailing_tread_setback_m", "gait.takeoff_pitch_pivot",
                        "stabilizer.walking.chest_pitch_rad"})
    if (key == k) return true;
  return false;
}

std::vector<std::string> deriveFromScene(ExperimentConfig& c, const KeySources& sources) {
  std::vector<std::string> lines;
  derivePhysicsRate(c, sources, lines);
  if (c.gait.footsteps != "stairs" || c.scene.num_steps < 1) return lines;
  GaitConfig& plan = c.gait.plan;

  // Swing apex: the paper's clearance over the largest rise a swing climbs, when the apex given
  // leaves less (at the paper's rise the paper's apex is exactly that: nothing is derived).
  // To the micrometre, so that 0.23 + 0.055 is stored as 0.285 (0.185 + 0.055 is 0.24 exactly).
  const double apex_m = std::round(stairSwingHeight(c.scene, plan) * 1e6) / 1e6;
  if (plan.swing_height_m < apex_m - 1e-9 &&
      derives(sources, "gait.swing_height_m", {"scene.step_height_m", "scene.num_steps", "gait.stair_mode"})) {
    const double rise_m = largestSwingRise(c.scene, plan);
    const bool two = plan.stair_mode == StairMode::kOneFootPerTread && rise_m != c.scene.step_height_m;
    lines.push_back("gait.swing_height_m = " + metres(apex_m) + " (derived from scene.step_height_m = " +
                    jsonNumber(c.scene.step_height_m) +
                    (two ? " and gait.stair_mode = one_foot_per_tread, two rises per swing" : "") +
                    ": the largest rise of a swing + " + metres(kSwingClearance_m) + ", the paper's clearance; was " +
                    metres(plan.swing_height_m) + "; set gait.swing_height_m to choose)");
    plan.swing_height_m = apex_m;
  }

  // Above the paper's rise the stance shank meets the next nosing as the weight comes onto the
  // upper tread: the CoM lifts earlier, the footsteps move back on their treads and the torso
  // leans forward. Measured (Bullet, realistic plant, noise seeds 0-9): the paper's plan (with the
  // derived apex) falls on 2 seeds at 0.20 m and 6 at 0.21 m; this plan, below.
  if (c.scene.step_height_m > kHighRise_m + 1e-9) {
    const auto derive = [&](const char* key, double& field, double value, const char* unit, const char* why) {
      if (field == value || !derives(sources, key, {"scene.step_height_m"})) return;
      lines.push_back(std::string(key) + " = " + jsonNumber(value) + " " + unit + " (derived from scene.step_height_m = " +
                      jsonNumber(c.scene.step_height_m) + " > " + jsonNumber(kHighRise_m) + " m: " + why + "; was " +
                      jsonNumber(field) + "; set " + key + " to choose)");
      field = value;
    };
    derive("gait.com_lift_before_s", c.gait.com_lift.com_lift_before_s, 1.0, "s", "the CoM lifts before the weight moves up");
    derive("gait.com_lift_after_s", c.gait.com_lift.com_lift_after_s, 0.8, "s", "and ends early in the upper single support");
    derive("gait.tread_setback_m", plan.tread_setback_m, 0.05, "m", "footsteps further from the next nosing");
    derive("gait.trailing_tread_setback_m", plan.trailing_tread_setback_m, 0.05, "m", "the second foot on each tread as the first");
    // A forward torso lean carries the CoM further ahead of the hips, so the leg just landed on the
    // upper tread holds it with its hips further back and its shank more upright, off the next
    // nosing, at the paper's CoM height (0.78 m; the 0.80 m derived before, a straighter trailing
    // leg, is no longer needed). Measured (Bullet, realistic plant, 1 kHz, noise seeds 0-9, five
    // rises): chest_pitch_rad 0.3 with the CoM at 0.78 m climbs every step on 10, 10, 10, 10, 8 and
    // 10 seeds at 0.19-0.24 m, no fall; the plan before (0.2 rad, 0.80 m) fell on 2 at 0.24 m.
    derive("stabilizer.walking.chest_pitch_rad", c.stabilizer.walking.chest_pitch_rad, kHighRiseChestPitch_rad, "rad",
           "the torso leans forward, the stance shank more upright");
  }

  // One foot per tread: a swing covers two runs and two rises. At the paper's 1.4 s single
  // support the robot falls; measured on the Airbus staircase (Bullet, realistic plant, noise
  // seeds 0-9), 1.6 s fell on 10 of 10 seeds, 1.8 s on 4, kOneFootPerTreadSingleSupport_s on none.
  if (plan.stair_mode == StairMode::kOneFootPerTread && c.scene.num_steps >= 2 &&
      plan.single_support_s < kOneFootPerTreadSingleSupport_s - 1e-9 &&
      derives(sources, "gait.single_support_s", {"gait.stair_mode"})) {
    lines.push_back("gait.single_support_s = " + jsonNumber(kOneFootPerTreadSingleSupport_s) +
                    " s (derived from gait.stair_mode = one_foot_per_tread: the shortest single support measured to "
                    "climb two rises per swing; was " + jsonNumber(plan.single_support_s) +
                    " s; set gait.single_support_s to choose)");
    plan.single_support_s = kOneFootPerTreadSingleSupport_s;
  }

  // One foot per tread: the lift to the two-rise apex, half_swing over half the single support,
  // is slow next to the takeoff pitch (takeoff_duration_s), so a sole pitched toe-down about its
  // centre lowers its toe into the floor it leaves (the reference's toe: 17.7 mm at 0.10 m rises,
  // 11.0 at 0.14, 5.9 at 0.185; 0.6 mm in the paper's plan): the sole is held on its toe, the
  // robot rolls onto the swing foot (over 400 N on it, none on the stance foot at 0.10 m) and fell
  // at the first takeoff on 0.10 and 0.14 m rises (Bullet, realistic plant, 1 kHz, noise seeds
  // 0-9: all 40 runs on 2 and 5 treads). clear_edge pitches about the point nearest the centre that
  // keeps the toe off the floor: every one of those 60 runs (0.10, 0.14, 0.185 m) climbs every step.
  // Pitching about the toe itself also climbed all 60, but the later single supports at 0.185 m
  // leaned the base more (up to 0.48 rad, the fall detector's limit 0.5; clear_edge 0.44, the
  // centre 0.33).
  SwingFootConfig& swing = c.gait.swing;
  if (plan.stair_mode == StairMode::kOneFootPerTread && c.scene.num_steps >= 2 &&
      swing.takeoff_pitch_pivot != "clear_edge" &&
      derives(sources, "gait.takeoff_pitch_pivot", {"gait.stair_mode"})) {
    lines.push_back("gait.takeoff_pitch_pivot = clear_edge (derived from gait.stair_mode = one_foot_per_tread: the "
                    "slow lift to a two-rise apex would lower the toe of the takeoff pitch into the floor; was " +
                    swing.takeoff_pitch_pivot + "; set gait.takeoff_pitch_pivot to choose)");
    swing.takeoff_pitch_pivot = "clear_edge";
  }
  return lines;
}

}  // namespace stairlab
