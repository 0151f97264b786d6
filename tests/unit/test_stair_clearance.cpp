// Clearance of a capsule from the staircase's blocks (stabilizer/StairClearance.h): against the
// nosing corner, the riser face, the tread top and the ground, worked out by hand on the paper's
// staircase (first riser at x = 0.12 m, 24 cm runs, 18.5 cm rises).
#include "stabilizer/StairClearance.h"

#include <gtest/gtest.h>

#include <cmath>

namespace stairlab {
namespace {

constexpr double kTol = 1e-12;

TEST(StairClearance, SegmentRectangleDistanceToCornerFaceAndInside) {
  const Eigen::Vector2d a(0.0, 0.0), b(0.0, 1.0);
  // A vertical segment beside a rectangle's face, above its corner, crossing it.
  EXPECT_NEAR(segmentRectangleDistance(a, b, 0.3, 1.0, 0.2, 0.5), 0.3, kTol);
  EXPECT_NEAR(segmentRectangleDistance(Eigen::Vector2d(0, 1), Eigen::Vector2d(0, 2), 0.3, 1.0, 0.2, 0.5),
              std::hypot(0.3, 0.5), kTol);
  EXPECT_EQ(segmentRectangleDistance(Eigen::Vector2d(-1, 0.3), Eigen::Vector2d(2, 0.3), 0.3, 1.0, 0.2, 0.5), 0.0);
  EXPECT_EQ(segmentRectangleDistance(Eigen::Vector2d(0.5, 0.3), Eigen::Vector2d(0.5, 0.3), 0.3, 1.0, 0.2, 0.5), 0.0);
  // A diagonal segment passing the corner (0.3, 0.5) by its perpendicular: the line x + z = 0.6
  // is 0.2 / sqrt(2) from the corner, both endpoints further.
  EXPECT_NEAR(segmentRectangleDistance(Eigen::Vector2d(0.0, 0.6), Eigen::Vector2d(0.6, 0.0), 0.3, 1.0, 0.5, 0.9),
              0.2 / std::sqrt(2.0), kTol);
}

TEST(StairClearance, ShankLeaningOverTheNextNosing) {
  const StairGeometry stairs;  // tread 2: riser at x = 0.36 m, top at z = 0.37 m
  // A shank capsule of radius 0.045 m leaning forward at 45 degrees, its axis on the line
  // z = x + 0.21: riser 2's nosing (0.36, 0.37) is |0.36 - 0.37 + 0.21| / sqrt(2) = 0.2 / sqrt(2)
  // from it, nearest inside the segment; tread 1's top and tread 3's nosing are further.
  const Eigen::Vector3d a(0.16, -0.09, 0.37), b(0.36, -0.09, 0.57);
  const StairClearance c = capsuleStairClearance(stairs, a, b, 0.045);
  EXPECT_NEAR(c.clearance_m, 0.2 / std::sqrt(2.0) - 0.045, kTol);
  EXPECT_EQ(c.tread, 2);
  // Moved forward until its axis crosses the nosing: in contact, -radius.
  const Eigen::Vector3d forward(0.2, 0.0, 0.0);
  const StairClearance hit = capsuleStairClearance(stairs, a + forward, b + forward, 0.045);
  EXPECT_DOUBLE_EQ(hit.clearance_m, -0.045);
  EXPECT_EQ(hit.tread, 2);
}

TEST(StairClearance, SphereAboveATreadAndBeforeTheStairs) {
  const StairGeometry stairs;
  // 0.1 m above tread 3's top (z 0.555) in the middle of its run: the tread top is nearest.
  const Eigen::Vector3d p(riserX(stairs, 3) + 0.12, 0.0, 0.655);
  const StairClearance c = capsuleStairClearance(stairs, p, p, 0.05);
  EXPECT_NEAR(c.clearance_m, 0.05, 1e-12);
  EXPECT_EQ(c.tread, 3);
  // On the ground 0.1 m before the first riser, 0.3 m up: the ground is 0.3 m below, the first
  // block's nosing (0.12, 0.185) is sqrt(0.1^2 + 0.115^2) away.
  const Eigen::Vector3d q(0.02, 0.0, 0.3);
  const StairClearance d = capsuleStairClearance(stairs, q, q, 0.0);
  EXPECT_NEAR(d.clearance_m, std::hypot(0.1, 0.115), 1e-12);
  EXPECT_EQ(d.tread, 1);
  const Eigen::Vector3d low(-1.0, 0.0, 0.04);
  EXPECT_NEAR(capsuleStairClearance(stairs, low, low, 0.01).clearance_m, 0.03, 1e-12);
  EXPECT_EQ(capsuleStairClearance(stairs, low, low, 0.01).tread, 0);
}

TEST(StairClearance, TheLandingIsDeeperThanARun) {
  const StairGeometry stairs;  // tread 5 is the 1 m landing from x = 1.08 m
  const Eigen::Vector3d p(riserX(stairs, 5) + 0.8, 0.0, treadHeight(stairs, 5) + 0.2);
  EXPECT_NEAR(capsuleStairClearance(stairs, p, p, 0.0).clearance_m, 0.2, 1e-12);
  EXPECT_EQ(capsuleStairClearance(stairs, p, p, 0.0).tread, 5);
}

}  // namespace
}  // namespace stairlab
