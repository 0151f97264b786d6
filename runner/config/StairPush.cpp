#include "runner/config/StairPush.h"

#include <stdexcept>

#include "stabilizer/TreadSupport.h"

namespace stairlab {

std::optional<Push> resolveStairPush(const StairPush& push, const FootstepPlan& plan) {
  if (!(push.impulse_ns > 0.0)) return std::nullopt;
  const int step = firstStepStandingOn(plan, push.tread);
  if (step == 0)
    throw std::invalid_argument("resolveStairPush: no single support of the plan stands on tread " + std::to_string(push.tread));
  Push p;
  p.time_s = singleSupportTime(plan, step, push.phase);
  p.duration_s = push.duration_s;
  p.link = push.link;
  const double force_n = push.impulse_ns / push.duration_s;
  switch (push.direction) {
    case PushDirection::kForward: p.force_x_n = force_n; break;
    case PushDirection::kBackward: p.force_x_n = -force_n; break;
    case PushDirection::kLeft: p.force_y_n = force_n; break;
    case PushDirection::kRight: p.force_y_n = -force_n; break;
  }
  return p;
}

}  // namespace stairlab
