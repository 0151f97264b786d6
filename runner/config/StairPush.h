// A push described by the gait, not by a clock (issue 22 §3): an impulse in a ground-plane
// direction at a fraction of the single support standing on a given tread, resolved to an absolute
// Push from the walking plan's timing. Its keys are scalars (`simulation.plant.push_impulse_ns`,
// ...), so sweeps, `stairlab push-limit` and `stairlab tune` vary them like any other key.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "runner/config/Push.h"
#include "stabilizer/FieldInfo.h"
#include "stabilizer/FootstepPlan.h"

namespace stairlab {

// Ground-plane directions in W: forward +x (up the stairs), backward -x, left +y, right -y.
enum class PushDirection { kForward, kBackward, kLeft, kRight };

inline const char* toString(PushDirection d) {
  switch (d) {
    case PushDirection::kForward: return "forward";
    case PushDirection::kBackward: return "backward";
    case PushDirection::kLeft: return "left";
    case PushDirection::kRight: return "right";
  }
  return nullptr;
}
inline bool parse(std::string_view text, PushDirection& d) {
  for (PushDirection c : {PushDirection::kForward, PushDirection::kBackward, PushDirection::kLeft, PushDirection::kRight})
    if (text == toString(c)) {
      d = c;
      return true;
    }
  return false;
}

// Off by default (impulse 0). The defaults place a push at mid single support on the third tread.
struct StairPush {
  double impulse_ns = 0.0;  // |force| x duration [N s]
  PushDirection direction = PushDirection::kForward;
  double phase = 0.5;       // fraction of the single support: 0 lift-off, 1 touchdown
  int tread = 3;            // the first single support standing on this tread (0: the ground)
  double duration_s = 0.1;
  std::string link = "body";
};

// Flat keys beside the plant's (leaf names are unique across the config: push_*).
template <class V>
void visitFields(StairPush& c, V&& v) {
  v("push_impulse_ns", c.impulse_ns,
    FieldInfo{"N·s", nonNegative(1000.0), "impulse of the gait-placed push (0: none), spread evenly over push_duration_s"});
  v("push_direction", c.direction,
    FieldInfo{"", anyValue(), "its direction in the ground plane: forward (+x, up the stairs), backward, left (+y) or right"});
  v("push_phase", c.phase,
    FieldInfo{"1", interval(0.0, 1.0), "its start as a fraction of the single support it falls in (0 lift-off, 0.5 mid, 1 touchdown)"});
  v("push_tread", c.tread,
    FieldInfo{"1", interval(0, 100),
              "the single support it falls in: the first whose stance foot stands on this tread (0 the ground; both feet "
              "per tread: step 2·tread, the trailing foot coming up)"});
  v("push_duration_s", c.duration_s, FieldInfo{"s", aboveUpTo(0.0, 10.0), "length of the gait-placed push"});
  v("push_link", c.link, FieldInfo{"", frameName(), "link pushed, at its centre of mass"});
}

// The Push that `push` makes on `plan`, or none when its impulse is 0. Throws std::invalid_argument
// when no single support of the plan stands on push.tread.
std::optional<Push> resolveStairPush(const StairPush& push, const FootstepPlan& plan);

}  // namespace stairlab
