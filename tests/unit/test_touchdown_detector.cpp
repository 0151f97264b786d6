// Touchdown as the paper's code detects it (controller-facts; lipm_walking_controller SingleSupport):
// only in the last third of single support, the sole within the distance of its contact on each
// axis (a box, not a ball), and the sensed vertical force above the threshold.
#include <gtest/gtest.h>

#include "stabilizer/TouchdownDetector.h"

namespace stairlab {
namespace {

TouchdownInput landed() {
  TouchdownInput in;
  in.single_support_progress = 0.9;
  in.target_position_W = Eigen::Vector3d(0.24, -0.09, 0.185);
  in.sole_position_W = in.target_position_W;
  in.vertical_force_n = 100.0;
  return in;
}

TEST(TouchdownDetector, DefaultsAreThePaperCodes) {
  const TouchdownConfig c;
  EXPECT_DOUBLE_EQ(c.touchdown_min_progress, 2.0 / 3.0);  // `liftPhase = remTime > duration / 3`
  EXPECT_EQ(c.touchdown_distance_m, 0.03);
  EXPECT_EQ(c.touchdown_force_n, 50.0);
}

TEST(TouchdownDetector, OnlyInTheLastThirdOfSingleSupport) {
  const TouchdownConfig c;
  TouchdownInput in = landed();
  EXPECT_TRUE(touchdownDetected(in, c));
  in.single_support_progress = 0.66;  // an early contact in the second third is pressed on as a swing
  EXPECT_FALSE(touchdownDetected(in, c));
  in.single_support_progress = 2.0 / 3.0;
  EXPECT_TRUE(touchdownDetected(in, c));
}

TEST(TouchdownDetector, DistanceIsCheckedPerAxis) {
  const TouchdownConfig c;
  TouchdownInput in = landed();
  // 2.5 cm off on two axes: 3.5 cm away, but within 3 cm on each axis.
  in.sole_position_W += Eigen::Vector3d(0.025, 0.025, 0.0);
  EXPECT_TRUE(touchdownDetected(in, c));
  in.sole_position_W.z() += 0.031;  // hovering 3.1 cm above its tread
  EXPECT_FALSE(touchdownDetected(in, c));
}

TEST(TouchdownDetector, NeedsTheForce) {
  const TouchdownConfig c;
  TouchdownInput in = landed();
  in.vertical_force_n = 50.0;  // strictly above
  EXPECT_FALSE(touchdownDetected(in, c));
}

}  // namespace
}  // namespace stairlab
