#include "stabilizer/ComHeightPlan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stairlab {

ComHeightPlan makeComHeightPlan(const FootstepPlan& plan, double com_height_m, const ComLiftConfig& config) {
  if (!(com_height_m > 0.0)) throw std::invalid_argument("makeComHeightPlan: com_height_m = " + std::to_string(com_height_m));
  if (!(config.com_lift_before_s >= 0.0) || !(config.com_lift_after_s >= 0.0))
    throw std::invalid_argument("makeComHeightPlan: com_lift_before_s, com_lift_after_s = " +
                                std::to_string(config.com_lift_before_s) + ", " + std::to_string(config.com_lift_after_s));
  ComHeightPlan out;
  out.com_height_m = com_height_m;
  const auto& c = plan.contacts;
  out.initial_surface_z_m = std::min(c[0].pose_W.translation().z(), c[1].pose_W.translation().z());
  for (int k = 0; k < plan.numPhases(); ++k) {
    const GaitPhase phase = phaseAt(plan, k == 0 ? 0.0 : plan.phase_end_s[k - 1]);
    if (phase.kind != PhaseKind::kDoubleSupport) continue;
    // Weight moves from the last support contacts[step] to the foot that just landed.
    const double dz = c[phase.step + 1].pose_W.translation().z() - c[phase.step].pose_W.translation().z();
    if (std::abs(dz) < 1e-9) continue;
    out.lifts.push_back({phase.start_s - config.com_lift_before_s, phase.end_s + config.com_lift_after_s, dz});
  }
  return out;
}

ComHeightReference comHeightAt(const ComHeightPlan& plan, double t_s) {
  ComHeightReference ref;
  ref.height_W_m = plan.initial_surface_z_m + plan.com_height_m;
  // Each lift adds its own smoothstep, so overlapping windows superpose (windows are in time order).
  for (const ComLiftWindow& lift : plan.lifts) {
    if (t_s >= lift.end_s) {
      ref.height_W_m += lift.delta_z_m;
      continue;
    }
    if (t_s <= lift.start_s) break;
    // Quintic smoothstep s(u) = 10u^3 - 15u^4 + 6u^5: s, s', s'' vanish at u = 0, s = 1 and
    // s' = s'' = 0 at u = 1, so the vertical acceleration is continuous.
    const double T = lift.end_s - lift.start_s;
    const double u = (t_s - lift.start_s) / T;
    ref.height_W_m += lift.delta_z_m * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
    ref.velocity_mps += lift.delta_z_m * 30.0 * u * u * (1.0 - u) * (1.0 - u) / T;
    ref.acceleration_mps2 += lift.delta_z_m * 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T * T);
  }
  return ref;
}

}  // namespace stairlab
