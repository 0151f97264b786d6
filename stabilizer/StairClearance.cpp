#include "stabilizer/StairClearance.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stairlab {
namespace {

double pointRectangleDistance(const Eigen::Vector2d& p, double x0, double x1, double z0, double z1) {
  const double dx = std::max({x0 - p.x(), 0.0, p.x() - x1});
  const double dz = std::max({z0 - p.y(), 0.0, p.y() - z1});
  return std::hypot(dx, dz);
}

double pointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

// Liang-Barsky: whether the segment meets the closed rectangle.
bool segmentMeetsRectangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double x0, double x1, double z0,
                           double z1) {
  double lo = 0.0, hi = 1.0;
  const Eigen::Vector2d d = b - a;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a.x() - x0, x1 - a.x(), a.y() - z0, z1 - a.y()};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double r = q[i] / p[i];
    if (p[i] < 0.0) lo = std::max(lo, r);
    else hi = std::min(hi, r);
    if (lo > hi) return false;
  }
  return true;
}

}  // namespace

double segmentRectangleDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double x0, double x1, double z0,
                                double z1) {
  if (segmentMeetsRectangle(a, b, x0, x1, z0, z1)) return 0.0;
  // Disjoint convex sets: the nearest pair has an endpoint of the segment or a corner of the
  // rectangle in it.
  double d = std::min(pointRectangleDistance(a, x0, x1, z0, z1), pointRectangleDistance(b, x0, x1, z0, z1));
  for (const double x : {x0, x1})
    for (const double z : {z0, z1}) d = std::min(d, pointSegmentDistance(Eigen::Vector2d(x, z), a, b));
  return d;
}

StairClearance capsuleStairClearance(const StairGeometry& stairs, const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W,
                                     double radius_m) {
  const Eigen::Vector2d a(a_W.x(), a_W.z()), b(b_W.x(), b_W.z());
  StairClearance best;
  double distance = std::max(0.0, std::min(a.y(), b.y()));  // the ground, z <= 0
  for (int k = 1; k <= stairs.num_steps; ++k) {
    const double height = treadHeight(stairs, k);
    if (height <= 0.0) continue;
    const double x0 = riserX(stairs, k);
    const double depth = k == stairs.num_steps ? stairs.landing_length_m : stairs.step_length_m;
    const double d = segmentRectangleDistance(a, b, x0, x0 + depth, 0.0, height);
    if (d < distance) {
      distance = d;
      best.tread = k;
    }
  }
  best.clearance_m = distance - radius_m;
  return best;
}

}  // namespace stairlab
