// DelayLine: the realistic plant's command and sensor latencies in whole physics steps.
#include <gtest/gtest.h>

#include "runner/sim/DelayLine.h"

namespace stairlab {
namespace {

// 5 ms at 1 kHz: a pushed value comes back exactly 5 pushes later; before that, the fill value.
TEST(DelayLine, ReturnsTheValuePushedLatencyStepsAgo) {
  DelayLine<int> d;
  d.start(0.005, 0.001, -1);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(d.push(k), -1) << k;
  for (int k = 5; k < 20; ++k) EXPECT_EQ(d.push(k), k - 5) << k;
}

// Zero latency passes the value through; fill() forgets the past.
TEST(DelayLine, ZeroLatencyPassesThroughAndFillResets) {
  DelayLine<int> now;
  now.start(0.0, 0.001, 0);
  EXPECT_EQ(now.push(7), 7);
  DelayLine<int> d;
  d.start(0.002, 0.001, 0);
  d.push(1);
  d.push(2);
  d.fill(9);
  EXPECT_EQ(d.push(3), 9);
  EXPECT_EQ(d.push(4), 9);
  EXPECT_EQ(d.push(5), 3);
}

}  // namespace
}  // namespace stairlab
