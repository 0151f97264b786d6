#include "stabilizer/TouchdownDetector.h"

namespace stairlab {

bool touchdownDetected(const TouchdownInput& input, const TouchdownConfig& config) {
  return input.single_support_progress >= config.touchdown_min_progress &&
         (input.sole_position_W - input.target_position_W).cwiseAbs().maxCoeff() <= config.touchdown_distance_m &&
         input.vertical_force_n > config.touchdown_force_n;
}

}  // namespace stairlab
