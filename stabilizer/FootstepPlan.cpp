#include "stabilizer/FootstepPlan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stairlab {
namespace {

void requirePositive(const char* function, const char* name, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw std::invalid_argument(std::string(function) + ": " + name + " = " + std::to_string(value));
  }
}

Contact flatContact(double x, double y, double z, Foot foot, int surface_id) {
  Contact c;
  c.pose_W = Eigen::Isometry3d::Identity();
  c.pose_W.translation() = Eigen::Vector3d(x, y, z);
  c.foot = foot;
  c.surface_id = surface_id;
  return c;
}

double footY(const GaitConfig& gait, Foot foot) {
  return foot == Foot::kLeft ? 0.5 * gait.foot_spacing_m : -0.5 * gait.foot_spacing_m;
}

}  // namespace

const char* toString(StairMode mode) {
  return mode == StairMode::kBothFeetPerTread ? "both_feet_per_tread" : "one_foot_per_tread";
}

bool parse(std::string_view text, StairMode& mode) {
  if (text == "both_feet_per_tread") {
    mode = StairMode::kBothFeetPerTread;
    return true;
  }
  if (text == "one_foot_per_tread") {
    mode = StairMode::kOneFootPerTread;
    return true;
  }
  return false;
}

const char* toString(PhaseKind kind) {
  switch (kind) {
    case PhaseKind::kInitialDoubleSupport: return "initial_double_support";
    case PhaseKind::kSingleSupport: return "single_support";
    case PhaseKind::kDoubleSupport: return "double_support";
    case PhaseKind::kFinalDoubleSupport: return "final_double_support";
  }
  return "unknown";
}

double riserX(const StairGeometry& stairs, int tread) {
  return stairs.first_riser_x_m + (tread - 1) * stairs.step_length_m;
}

double treadHeight(const StairGeometry& stairs, int tread) {
  return tread * stairs.step_height_m;
}

double surfaceHeightAt(const StairGeometry& s, double x_m) {
  if (s.num_steps <= 0 || x_m < s.first_riser_x_m) return 0.0;
  const int k = static_cast<int>(std::floor((x_m - s.first_riser_x_m) / s.step_length_m)) + 1;
  const double top_end = s.first_riser_x_m + (s.num_steps - 1) * s.step_length_m + s.landing_length_m;
  if (x_m > top_end) return 0.0;
  return std::min(k, s.num_steps) * s.step_height_m;
}

double largestSwingRise(const StairGeometry& stairs, const GaitConfig& gait) {
  const bool one_per_tread = gait.stair_mode == StairMode::kOneFootPerTread;
  // In mode (iii) a swing goes from tread k - 2 to tread k (except the first and the last).
  const int max_rises = (one_per_tread && stairs.num_steps >= 2) ? 2 : 1;
  return max_rises * stairs.step_height_m;
}

double stairSwingHeight(const StairGeometry& stairs, const GaitConfig& gait) {
  return largestSwingRise(stairs, gait) + kSwingClearance_m;
}

FootstepPlan makePlan(std::vector<Contact> contacts, const GaitConfig& gait) {
  if (contacts.size() < 2) {
    throw std::invalid_argument("makePlan: number of contacts = " + std::to_string(contacts.size()));
  }
  for (std::size_t i = 1; i < contacts.size(); ++i) {
    if (contacts[i].foot == contacts[i - 1].foot) {
      throw std::invalid_argument("makePlan: contacts do not alternate feet at index " +
                                  std::to_string(i));
    }
  }
  requirePositive("makePlan", "single_support_s", gait.single_support_s);
  requirePositive("makePlan", "double_support_s", gait.double_support_s);
  requirePositive("makePlan", "initial_double_support_s", gait.initial_double_support_s);
  requirePositive("makePlan", "final_double_support_s", gait.final_double_support_s);

  FootstepPlan plan;
  plan.contacts = std::move(contacts);
  plan.gait = gait;
  const int n = plan.numSteps();
  plan.phase_end_s.resize(2 * n + 1);
  double t = gait.initial_double_support_s;
  plan.phase_end_s[0] = t;
  for (int i = 1; i <= n; ++i) {
    t += gait.single_support_s;
    plan.phase_end_s[2 * i - 1] = t;
    t += (i < n) ? gait.double_support_s : gait.final_double_support_s;
    plan.phase_end_s[2 * i] = t;
  }
  return plan;
}

FootstepPlan makeStairPlan(const StairGeometry& stairs, const GaitConfig& gait) {
  if (stairs.num_steps < 1) {
    throw std::invalid_argument("makeStairPlan: num_steps = " + std::to_string(stairs.num_steps));
  }
  // A zero rise is allowed: the same footsteps on flat ground (the sweeps' baseline height).
  if (!(stairs.step_height_m >= 0.0) || !std::isfinite(stairs.step_height_m))
    throw std::invalid_argument("makeStairPlan: step_height_m = " + std::to_string(stairs.step_height_m));
  requirePositive("makeStairPlan", "step_length_m", stairs.step_length_m);
  if (!std::isfinite(stairs.first_riser_x_m)) {
    throw std::invalid_argument("makeStairPlan: first_riser_x_m = " + std::to_string(stairs.first_riser_x_m));
  }
  const bool one_per_tread = gait.stair_mode == StairMode::kOneFootPerTread;
  const double max_rise_m = largestSwingRise(stairs, gait);
  if (!(gait.swing_height_m > max_rise_m)) {
    throw std::invalid_argument("makeStairPlan: swing_height_m = " +
                                std::to_string(gait.swing_height_m) +
                                " does not exceed the largest rise of a swing " +
                                std::to_string(max_rise_m));
  }

  const Foot lead = gait.first_swing_foot;
  const Foot trail = otherFoot(lead);
  // Tread centres at k * run, shifted so that the first riser is at first_riser_x_m (written as a
  // shift so that a staircase with first_riser_x_m = run / 2 gives exactly k * run).
  const double shift = stairs.first_riser_x_m - 0.5 * stairs.step_length_m;
  const double x0 = (0.5 * stairs.step_length_m - kStairStartSetback_m) + shift;
  std::vector<Contact> contacts;
  contacts.reserve(2 * stairs.num_steps + 2);
  contacts.push_back(flatContact(x0, footY(gait, lead), 0.0, lead, 0));
  contacts.push_back(flatContact(x0, footY(gait, trail), 0.0, trail, 0));
  for (int k = 1; k <= stairs.num_steps; ++k) {
    // The landing keeps its centre: it is as deep as the robot needs.
    const double centre = k * stairs.step_length_m + shift;
    const double x = centre - (k < stairs.num_steps ? gait.tread_setback_m : 0.0);
    const double z = treadHeight(stairs, k);
    if (one_per_tread) {
      const Foot foot = (k % 2 == 1) ? lead : trail;
      contacts.push_back(flatContact(x, footY(gait, foot), z, foot, k));
    } else {
      contacts.push_back(flatContact(x, footY(gait, lead), z, lead, k));
      const double x_trail = centre - (k < stairs.num_steps ? gait.trailing_tread_setback_m : 0.0);
      contacts.push_back(flatContact(x_trail, footY(gait, trail), z, trail, k));
    }
  }
  // A heel set back over the tread's edge is not supported: the contact's sole is the part of it
  // on the tread that is symmetric about the sole centre, so that the wrench distribution and the
  // pattern keep the CoP there.
  for (Contact& c : contacts) {
    if (c.surface_id < 1 || c.surface_id >= stairs.num_steps) continue;
    const double heel_x = c.pose_W.translation().x() - c.half_length_m;
    const double edge_x = riserX(stairs, c.surface_id);
    if (heel_x < edge_x) c.half_length_m -= edge_x - heel_x;
  }
  if (one_per_tread) {
    const Foot foot = otherFoot(contacts.back().foot);
    const int k = stairs.num_steps;
    contacts.push_back(flatContact(k * stairs.step_length_m + shift - (k < stairs.num_steps ? gait.tread_setback_m : 0.0), footY(gait, foot),
                                   treadHeight(stairs, k), foot, k));
  }
  return makePlan(std::move(contacts), gait);
}

FootstepPlan makeFlatPlan(int num_steps, double step_length_m, const GaitConfig& gait) {
  if (num_steps < 2) {
    throw std::invalid_argument("makeFlatPlan: num_steps = " + std::to_string(num_steps));
  }
  if (!std::isfinite(step_length_m)) {
    throw std::invalid_argument("makeFlatPlan: step_length_m = " + std::to_string(step_length_m));
  }
  std::vector<Contact> contacts;
  contacts.reserve(num_steps + 2);
  Foot foot = gait.first_swing_foot;
  contacts.push_back(flatContact(0.0, footY(gait, foot), 0.0, foot, 0));
  foot = otherFoot(foot);
  contacts.push_back(flatContact(0.0, footY(gait, foot), 0.0, foot, 0));
  for (int k = 1; k <= num_steps; ++k) {
    foot = otherFoot(foot);
    const double x = std::min(k, num_steps - 1) * step_length_m;
    contacts.push_back(flatContact(x, footY(gait, foot), 0.0, foot, 0));
  }
  return makePlan(std::move(contacts), gait);
}

FootstepPlan makeStandPlan(const GaitConfig& gait) {
  const Foot first = gait.first_swing_foot;
  return makePlan({flatContact(0.0, footY(gait, first), 0.0, first, 0),
                   flatContact(0.0, footY(gait, otherFoot(first)), 0.0, otherFoot(first), 0)},
                  gait);
}

GaitPhase phaseAt(const FootstepPlan& plan, double t_s) {
  GaitPhase phase;
  const int num_phases = plan.numPhases();
  if (num_phases == 0) {
    return phase;
  }
  const auto& ends = plan.phase_end_s;
  const int k = static_cast<int>(std::upper_bound(ends.begin(), ends.end(), t_s) - ends.begin());
  phase.index = std::min(k, num_phases - 1);
  phase.start_s = phase.index == 0 ? 0.0 : ends[phase.index - 1];
  phase.end_s = ends[phase.index];
  phase.progress = std::clamp((t_s - phase.start_s) / (phase.end_s - phase.start_s), 0.0, 1.0);

  const int n = plan.numSteps();
  const auto setDoubleSupport = [&](int first) {
    for (int c = first; c <= first + 1; ++c) {
      (plan.contacts[c].foot == Foot::kLeft ? phase.left_contact : phase.right_contact) = c;
    }
  };
  if (phase.index == 0) {
    phase.kind = PhaseKind::kInitialDoubleSupport;
    phase.step = 0;
    setDoubleSupport(0);
  } else if (phase.index % 2 == 1) {
    const int i = (phase.index + 1) / 2;
    phase.kind = PhaseKind::kSingleSupport;
    phase.step = i;
    phase.support_contact = i;
    phase.swing_from_contact = i - 1;
    phase.swing_to_contact = i + 1;
    phase.support_foot = plan.contacts[i].foot;
    phase.swing_foot = plan.contacts[i - 1].foot;
    (phase.support_foot == Foot::kLeft ? phase.left_contact : phase.right_contact) = i;
  } else {
    const int i = phase.index / 2;
    phase.kind = i == n ? PhaseKind::kFinalDoubleSupport : PhaseKind::kDoubleSupport;
    phase.step = i;
    setDoubleSupport(i);
  }
  return phase;
}

double pressureRatioRamp(double rho_init, double progress) {
  const double s = std::clamp(progress, 0.0, 1.0);
  return rho_init + (1.0 - 2.0 * rho_init) * s;
}

double pressureRatio(const FootstepPlan& plan, const GaitPhase& phase) {
  const auto leftShare = [](Foot foot) { return foot == Foot::kLeft ? 1.0 : 0.0; };
  const double s = std::clamp(phase.progress, 0.0, 1.0);
  switch (phase.kind) {
    case PhaseKind::kSingleSupport:
      return leftShare(phase.support_foot);
    case PhaseKind::kDoubleSupport:
      // The foot of contacts[step] carried the previous single support.
      return pressureRatioRamp(leftShare(plan.contacts[phase.step].foot), s);
    case PhaseKind::kInitialDoubleSupport:
      // The first single support stands on contacts[1]; without one the robot stands evenly.
      if (plan.numSteps() == 0) return 0.5;
      return 0.5 + (leftShare(plan.contacts[1].foot) - 0.5) * s;
    case PhaseKind::kFinalDoubleSupport:
      return leftShare(plan.contacts[phase.step].foot) +
             (0.5 - leftShare(plan.contacts[phase.step].foot)) * s;
  }
  return 0.5;
}

}  // namespace stairlab
