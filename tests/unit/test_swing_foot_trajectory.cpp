#include "stabilizer/SwingFootTrajectory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "stabilizer/FootstepPlan.h"
#include "tests/AllocationCounter.h"

namespace stairlab {
namespace {

// Values of order 1 through a handful of polynomial evaluations: rounding stays below 1e-12.
constexpr double kExactTol = 1e-12;
// Single-support duration of the paper (Sec. IV-B).
constexpr double kSingleSupport = 1.4;
// Swing shapes: flat straight lift, a takeoff offset and pitch with a landing pitch, and the same
// pitched about the points that keep HRP-4's toe, then heel, off their contacts (clear_edge).
const SwingFootShape kShapes[] = {SwingFootShape{}, SwingFootShape{-0.03, 0.6, -0.1},
                                  SwingFootShape{-0.03, 0.6, -0.1, 0.112}};

std::string thrownMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no exception>";
}

Eigen::Isometry3d pose(double x, double y, double z, double yaw = 0.0, double pitch = 0.0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  return X;
}

struct Case {
  Eigen::Isometry3d takeoff, landing;
  double swing_height_m;
};

// Seeded random swings in the range of stair steps: up to 40 cm forward, +-20 cm rise, yaw and
// pitch changes, apex 4 to 10 cm above the higher contact.
std::vector<Case> randomCases(int count) {
  std::mt19937 rng(1404);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Case> cases;
  for (int i = 0; i < count; ++i) {
    Case c;
    c.takeoff = pose(u(rng), u(rng), 0.5 + 0.5 * u(rng), 0.5 * u(rng), 0.2 * u(rng));
    const Eigen::Vector3d p = c.takeoff.translation();
    c.landing = pose(p.x() + 0.2 + 0.2 * u(rng), p.y() + 0.1 * u(rng), p.z() + 0.2 * u(rng),
                     0.5 * u(rng), 0.2 * u(rng));
    c.swing_height_m =
        std::abs(c.landing.translation().z() - p.z()) + 0.07 + 0.03 * u(rng);
    cases.push_back(c);
  }
  return cases;
}

// World-frame rotation vector taking Ra to Rb: Rb = exp([r]) Ra.
Eigen::Vector3d rotationVector(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb) {
  const Eigen::AngleAxisd aa(Rb * Ra.transpose());
  return aa.angle() * aa.axis();
}

// max |jerk| and |angular jerk| measured by differences of the accelerations on a fine grid.
double measuredJerk(const SwingFootTrajectory& trajectory) {
  constexpr double dt = 1e-4;
  double jerk = 0.0;
  SwingFootState prev = trajectory.evaluate(0.0);
  for (double t = dt; t <= trajectory.duration_s(); t += dt) {
    const SwingFootState s = trajectory.evaluate(t);
    jerk = std::max(jerk, (s.acceleration_W - prev.acceleration_W).norm() / dt);
    jerk = std::max(jerk, (s.angular_acceleration_W - prev.angular_acceleration_W).norm() / dt);
    prev = s;
  }
  return jerk;
}

TEST(SwingFootTrajectory, DefaultsAreTheControllerNumbers) {
  const SwingFootConfig config;
  EXPECT_EQ(config.takeoff_duration_s, 0.42);  // controller-facts: takeoff phase 0.42 s
  EXPECT_EQ(config.landing_duration_s, 0.1);   // controller-facts: landing phase 0.1 s
  std::set<std::string> keys;
  SwingFootConfig mutable_config;
  visitFields(mutable_config, [&](const char* key, auto&, const FieldInfo&) { keys.insert(key); });
  EXPECT_EQ(keys.size(), 11u);
  EXPECT_EQ(config.swing_height_profile, "half_swing");  // the paper's code's rest-to-rest law
  EXPECT_EQ(config.takeoff_pitch_pivot, "sole_centre");  // the paper's code pitches about the centre
  // controller-facts: takeoff offset −3 cm right, −2 cm left, takeoff pitch 0.6 rad right.
  EXPECT_EQ(config.takeoff_offset_right_m, -0.03);
  EXPECT_EQ(config.takeoff_offset_left_m, -0.02);
  EXPECT_EQ(config.takeoff_pitch_right_rad, 0.6);
}

TEST(SwingFootTrajectory, EndpointsAreExactAndAtRest) {
  // Accelerations at the end go through the quintic's largest coefficients (~1e4 on a 0.1 s
  // piece): allow 1e-9 there.
  constexpr double kEndRateTol = 1e-9;
  for (const SwingFootShape& shape : kShapes)
  for (const Case& c : randomCases(50)) {
    const SwingFootTrajectory trajectory(c.takeoff, c.landing, kSingleSupport, c.swing_height_m, {}, shape);
    for (const auto& [t, target] : {std::pair{0.0, c.takeoff}, std::pair{kSingleSupport, c.landing}}) {
      const SwingFootState s = trajectory.evaluate(t);
      EXPECT_TRUE(s.pose_W.translation().isApprox(target.translation(), kExactTol));
      EXPECT_TRUE(s.pose_W.linear().isApprox(target.linear(), kExactTol));
      EXPECT_LT(s.velocity_W.norm(), kEndRateTol);
      EXPECT_LT(s.acceleration_W.norm(), kEndRateTol);
      EXPECT_LT(s.angular_velocity_W.norm(), kEndRateTol);
      EXPECT_LT(s.angular_acceleration_W.norm(), kEndRateTol);
    }
    // Outside [0, T] the trajectory holds its end poses.
    EXPECT_TRUE(trajectory.evaluate(-1.0).pose_W.isApprox(c.takeoff, kExactTol));
    EXPECT_TRUE(trajectory.evaluate(9.0).pose_W.isApprox(c.landing, kExactTol));
  }
}

// Velocities and accelerations are the derivatives of the returned poses and velocities:
// central differences with step h. Position: error <= h²/6 max|jerk| + rounding ~1e-16/h.
// Velocity -> acceleration: the jerk jumps at knots, so the error is <= h/2 max|jerk| there.
TEST(SwingFootTrajectory, DerivativesMatchFiniteDifferences) {
  constexpr double h_p = 1e-5;
  constexpr double h_v = 1e-7;
  for (const SwingFootShape& shape : kShapes)
  for (const Case& c : randomCases(20)) {
    const SwingFootTrajectory trajectory(c.takeoff, c.landing, kSingleSupport, c.swing_height_m, {}, shape);
    const double jerk = measuredJerk(trajectory);
    const double tol_p = h_p * h_p / 6.0 * 2.0 * jerk + 1e-10;
    const double tol_v = h_v / 2.0 * 2.0 * jerk + 1e-7;  // rounding: 1e-15 / h_v
    std::vector<double> times;
    for (double t = 0.01; t < kSingleSupport - 0.01; t += 0.013) {
      times.push_back(t);
    }
    for (double knot : trajectory.knotTimes_s()) {
      if (knot > 0.0 && knot < kSingleSupport) {
        times.push_back(knot);
      }
    }
    for (double t : times) {
      SCOPED_TRACE("t = " + std::to_string(t));
      const SwingFootState s = trajectory.evaluate(t);
      const SwingFootState pp = trajectory.evaluate(t + h_p), pm = trajectory.evaluate(t - h_p);
      const SwingFootState vp = trajectory.evaluate(t + h_v), vm = trajectory.evaluate(t - h_v);
      const Eigen::Vector3d v_fd =
          (pp.pose_W.translation() - pm.pose_W.translation()) / (2.0 * h_p);
      const Eigen::Vector3d w_fd = rotationVector(pm.pose_W.linear(), pp.pose_W.linear()) / (2.0 * h_p);
      EXPECT_LT((v_fd - s.velocity_W).norm(), tol_p);
      EXPECT_LT((w_fd - s.angular_velocity_W).norm(), tol_p);
      const Eigen::Vector3d a_fd = (vp.velocity_W - vm.velocity_W) / (2.0 * h_v);
      const Eigen::Vector3d dw_fd = (vp.angular_velocity_W - vm.angular_velocity_W) / (2.0 * h_v);
      EXPECT_LT((a_fd - s.acceleration_W).norm(), tol_v);
      EXPECT_LT((dw_fd - s.angular_acceleration_W).norm(), tol_v);
    }
  }
}

// C²: position, velocity and acceleration do not jump at the knots. Over [t - d, t + d] a
// continuous quantity changes by at most 2 d max|derivative|; the bounds are measured on the
// trajectory (speed, acceleration and jerk on a 1e-4 s grid) with a factor 2 for safety. A jump
// of 1 mm/s² would exceed the acceleration tolerance (2e-9 s * 2 * jerk ~ 1e-4) tenfold.
TEST(SwingFootTrajectory, ContinuousAcrossKnots) {
  constexpr double d = 1e-9;
  for (const SwingFootShape& shape : kShapes)
  for (const Case& c : randomCases(20)) {
    const SwingFootTrajectory trajectory(c.takeoff, c.landing, kSingleSupport, c.swing_height_m, {}, shape);
    double speed = 0.0, accel = 0.0;
    for (double t = 0.0; t <= kSingleSupport; t += 1e-4) {
      const SwingFootState s = trajectory.evaluate(t);
      speed = std::max({speed, s.velocity_W.norm(), s.angular_velocity_W.norm()});
      accel = std::max({accel, s.acceleration_W.norm(), s.angular_acceleration_W.norm()});
    }
    const double jerk = measuredJerk(trajectory);
    ASSERT_LT(2.0 * d * 2.0 * jerk, 1e-4);
    const auto& knots = trajectory.knotTimes_s();
    for (int k = 1; k < 4; ++k) {
      SCOPED_TRACE("knot " + std::to_string(k));
      const SwingFootState before = trajectory.evaluate(knots[k] - d);
      const SwingFootState after = trajectory.evaluate(knots[k] + d);
      EXPECT_LT((after.pose_W.translation() - before.pose_W.translation()).norm(),
                2.0 * d * 2.0 * speed + kExactTol);
      EXPECT_LT((after.velocity_W - before.velocity_W).norm(), 2.0 * d * 2.0 * accel + kExactTol);
      EXPECT_LT((after.acceleration_W - before.acceleration_W).norm(),
                2.0 * d * 2.0 * jerk + kExactTol);
      EXPECT_LT((after.angular_velocity_W - before.angular_velocity_W).norm(),
                2.0 * d * 2.0 * accel + kExactTol);
      EXPECT_LT((after.angular_acceleration_W - before.angular_acceleration_W).norm(),
                2.0 * d * 2.0 * jerk + kExactTol);
    }
  }
}

// Paper, Sec. IV-B: "the apex of swing foot trajectories for each step is set to 24 cm", here
// above the lower contact: reached exactly at the apex (the apex knot for knots, half the single
// support for half_swing) and never exceeded.
TEST(SwingFootTrajectory, ApexIsSwingHeightAboveTheLowerContact) {
  const double h = GaitConfig{}.swing_height_m;
  const struct {
    double z0, z1;
  } steps[] = {{0.0, 0.185}, {0.185, 0.0}, {0.3, 0.3}, {0.555, 0.74}};
  for (const char* profile : {"knots", "half_swing"})
  for (const auto& step : steps) {
    SCOPED_TRACE(std::string(profile) + ": z0 = " + std::to_string(step.z0) + ", z1 = " + std::to_string(step.z1));
    SwingFootConfig config;
    config.swing_height_profile = profile;
    const SwingFootTrajectory trajectory(pose(0, 0, step.z0), pose(0.24, 0, step.z1),
                                         kSingleSupport, h, config);
    const double apex = std::min(step.z0, step.z1) + h;
    const double t_apex = profile == std::string("knots") ? trajectory.knotTimes_s()[2] : 0.5 * kSingleSupport;
    EXPECT_NEAR(trajectory.apexHeight_W_m(), apex, kExactTol);
    EXPECT_NEAR(trajectory.evaluate(t_apex).pose_W.translation().z(), apex, kExactTol);
    double z_max = -1.0;
    for (double t = 0.0; t <= kSingleSupport; t += 1e-4) {
      z_max = std::max(z_max, trajectory.evaluate(t).pose_W.translation().z());
    }
    EXPECT_LE(z_max, apex + kExactTol);
  }
}

// Takeoff phase: the foot rises with x, y and orientation fixed; landing phase: it descends
// vertically onto the landing pose (controller-facts); in between x never leaves [x0, x1].
TEST(SwingFootTrajectory, VerticalTakeoffAndLanding) {
  for (const Case& c : randomCases(20)) {
    const SwingFootTrajectory trajectory(c.takeoff, c.landing, kSingleSupport, c.swing_height_m);
    const auto& knots = trajectory.knotTimes_s();
    EXPECT_NEAR(knots[1], 0.42, kExactTol);
    EXPECT_NEAR(knots[3], kSingleSupport - 0.1, kExactTol);
    double z_prev = -1e9;
    for (double t = 0.0; t <= knots[1]; t += 1e-3) {
      const SwingFootState s = trajectory.evaluate(t);
      EXPECT_EQ(s.pose_W.translation().head<2>(), c.takeoff.translation().head<2>());
      EXPECT_TRUE(s.pose_W.linear().isApprox(c.takeoff.linear(), kExactTol));
      EXPECT_GE(s.pose_W.translation().z(), z_prev);
      z_prev = s.pose_W.translation().z();
    }
    z_prev = 1e9;
    for (double t = knots[3]; t <= kSingleSupport; t += 1e-3) {
      const SwingFootState s = trajectory.evaluate(t);
      EXPECT_TRUE(s.pose_W.translation().head<2>().isApprox(c.landing.translation().head<2>(),
                                                            kExactTol));
      EXPECT_TRUE(s.pose_W.linear().isApprox(c.landing.linear(), kExactTol));
      EXPECT_LE(s.pose_W.translation().z(), z_prev);
      EXPECT_GE(s.pose_W.translation().z(), c.landing.translation().z() - kExactTol);
      z_prev = s.pose_W.translation().z();
    }
    const Eigen::Vector2d x0 = c.takeoff.translation().head<2>();
    const Eigen::Vector2d dx = c.landing.translation().head<2>() - x0;
    for (double t = 0.0; t <= kSingleSupport; t += 1e-3) {
      const double s = (trajectory.evaluate(t).pose_W.translation().head<2>() - x0).dot(dx) /
                       dx.squaredNorm();
      EXPECT_GE(s, -kExactTol);
      EXPECT_LE(s, 1.0 + kExactTol);
    }
  }
}

// The sole (a box of the contact's half-length, bottom at the sole frame origin) never enters
// the staircase of StairGeometry: wherever its toe is past riser j, its bottom is above tread j.
// While it straddles a riser, it passes at least kNosingClearance above that nosing.
void expectClearsStairs(const StairGeometry& stairs, const GaitConfig& gait) {
  constexpr double kNosingClearance = 0.03;  // design margin of the knots profile's ratios [m]
  const FootstepPlan plan = makeStairPlan(stairs, gait);
  SwingFootConfig config;
  config.swing_height_profile = "knots";  // half_swing: ShapedAirbusSwingsClearTheNosings
  for (int i = 1; i <= plan.numSteps(); ++i) {
    SCOPED_TRACE("step " + std::to_string(i));
    const Contact& from = plan.contacts[i - 1];
    const Contact& to = plan.contacts[i + 1];
    const SwingFootTrajectory trajectory(from.pose_W, to.pose_W, gait.single_support_s,
                                         gait.swing_height_m, config);
    double min_nosing = 1e9;
    for (double t = 0.0; t <= gait.single_support_s; t += 5e-4) {
      const Eigen::Vector3d p = trajectory.evaluate(t).pose_W.translation();
      const double heel = p.x() - from.half_length_m;
      const double toe = p.x() + from.half_length_m;
      int tread_under = 0;
      for (int j = 1; j <= stairs.num_steps; ++j) {
        if (riserX(stairs, j) < toe) {
          tread_under = j;
        }
        if (heel < riserX(stairs, j) && riserX(stairs, j) < toe) {
          min_nosing = std::min(min_nosing, p.z() - treadHeight(stairs, j));
        }
      }
      ASSERT_GE(p.z(), treadHeight(stairs, tread_under) - kExactTol) << "t = " << t;
    }
    EXPECT_GE(min_nosing, kNosingClearance);
  }
}

// The shaped swings of the paper's code (takeoff offset and pitch per foot, SwingFootConfig
// defaults) on the Airbus staircase: the sole's bottom edge, pitched, never enters a tread (heel
// and toe checked against the tread under each) and passes every nosing it straddles with at
// least 1 cm (a design margin: the toe of a pitched sole is lower than its centre). Both height
// profiles (swing_height_profile); half_swing within kHalfSwingToeDip of the treads.
TEST(SwingFootTrajectory, ShapedAirbusSwingsClearTheNosings) {
  constexpr double kNosingClearance = 0.01;
  // half_swing lifts the sole centre slower than the toe-down pitch lowers the toe: the toe
  // dips 0.57 mm into its tread early in the takeoff (as in the paper's code, which pitches the
  // sole about its centre too); bounded here at 1 mm.
  constexpr double kHalfSwingToeDip = 0.001;
  const StairGeometry stairs;
  const GaitConfig gait;
  const FootstepPlan plan = makeStairPlan(stairs, gait);
  for (const char* profile : {"knots", "half_swing"}) {
    SCOPED_TRACE(profile);
    SwingFootConfig config;
    config.swing_height_profile = profile;
    auto treadUnder = [&](double x) {
      int tread = 0;
      for (int j = 1; j <= stairs.num_steps; ++j) {
        if (riserX(stairs, j) < x) tread = j;
      }
      return tread;
    };
    for (int i = 1; i <= plan.numSteps(); ++i) {
      SCOPED_TRACE("step " + std::to_string(i));
      const Contact& from = plan.contacts[i - 1];
      const Contact& to = plan.contacts[i + 1];
      const SwingFootShape shape = swingFootShape(config, to.foot, to.half_length_m);
      EXPECT_NE(shape.takeoff_pitch_rad, 0.0);
      const SwingFootTrajectory trajectory(from.pose_W, to.pose_W, gait.single_support_s, gait.swing_height_m,
                                           config, shape);
      double min_nosing = 1e9, worst_dip = 0.0;
      for (double t = 0.0; t <= gait.single_support_s; t += 5e-4) {
        const Eigen::Isometry3d X = trajectory.evaluate(t).pose_W;
        const Eigen::Vector3d heel = X * Eigen::Vector3d(-from.half_length_m, 0.0, 0.0);
        const Eigen::Vector3d toe = X * Eigen::Vector3d(from.half_length_m, 0.0, 0.0);
        for (const Eigen::Vector3d& p : {heel, toe}) {
          worst_dip = std::min(worst_dip, p.z() - treadHeight(stairs, treadUnder(p.x())));
        }
        for (int j = 1; j <= stairs.num_steps; ++j) {
          const double x = riserX(stairs, j);
          if (heel.x() < x && x < toe.x()) {
            const double z = heel.z() + (x - heel.x()) / (toe.x() - heel.x()) * (toe.z() - heel.z());
            min_nosing = std::min(min_nosing, z - treadHeight(stairs, j));
          }
        }
      }
      EXPECT_GE(min_nosing, kNosingClearance);
      EXPECT_GE(worst_dip, profile == std::string("knots") ? -kExactTol : -kHalfSwingToeDip) << "tread entered";
    }
  }
}

// swing_height_profile = half_swing (the paper's code): the height is the rest-to-rest quintic
// z0 + (z_apex - z0)(10s³ - 15s⁴ + 6s⁵), s = t / (T/2), up to the apex at T/2, then the same law
// down to the landing height, whatever the height ratios; x, y and pitch keep the knots' laws.
TEST(SwingFootTrajectory, HalfSwingHeightIsTheRestToRestQuinticOfEachHalf) {
  const double z0 = 0.0, z1 = 0.185, apex = z0 + 0.24;
  SwingFootConfig knots, half;
  knots.swing_height_profile = "knots";
  half.swing_height_profile = "half_swing";
  half.takeoff_height_ratio = 0.3;  // unused by half_swing
  const SwingFootShape shape{-0.03, 0.6, 0.0};
  const SwingFootTrajectory a(pose(0, 0, z0), pose(0.24, 0, z1), kSingleSupport, 0.24, knots, shape);
  const SwingFootTrajectory b(pose(0, 0, z0), pose(0.24, 0, z1), kSingleSupport, 0.24, half, shape);
  const double T2 = 0.5 * kSingleSupport;
  for (double t = 0.0; t <= kSingleSupport; t += 0.01) {
    const bool up = t < T2;
    const double s = up ? t / T2 : (t - T2) / T2;
    const double from = up ? z0 : apex, to = up ? apex : z1;
    const double law = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    const double law_v = 30.0 * s * s * (1.0 - s) * (1.0 - s) / T2;
    const SwingFootState x = b.evaluate(t), y = a.evaluate(t);
    EXPECT_NEAR(x.pose_W.translation().z(), from + (to - from) * law, kExactTol) << "t = " << t;
    EXPECT_NEAR(x.velocity_W.z(), (to - from) * law_v, 1e-10) << "t = " << t;
    EXPECT_NEAR((x.pose_W.translation() - y.pose_W.translation()).head<2>().norm(), 0.0, kExactTol) << "t = " << t;
    EXPECT_LT(Eigen::AngleAxisd(x.pose_W.linear() * y.pose_W.linear().transpose()).angle(), 1e-12) << "t = " << t;
  }
  // The foot lands and takes off at rest vertically: zero vertical velocity and acceleration at
  // t = 0 and t = T (the default law's point: no downward speed at touchdown, no takeoff kick).
  for (double t : {0.0, kSingleSupport}) {
    const SwingFootState x = b.evaluate(t);
    EXPECT_NEAR(x.velocity_W.z(), 0.0, 1e-12) << "t = " << t;
    EXPECT_NEAR(x.acceleration_W.z(), 0.0, 1e-9) << "t = " << t;
  }
  EXPECT_NEAR(b.evaluate(kSingleSupport).pose_W.translation().z(), z1, kExactTol);
  // Slower lift than the knots' profile: at the end of takeoff (0.42 s) 68% of the rise, not 90%.
  EXPECT_LT(b.evaluate(half.takeoff_duration_s).pose_W.translation().z(),
            a.evaluate(knots.takeoff_duration_s).pose_W.translation().z() - 0.04);
  SwingFootConfig bad;
  bad.swing_height_profile = "fast";
  EXPECT_EQ(thrownMessage([&] { SwingFootTrajectory(pose(0, 0, 0), pose(0.2, 0, 0), kSingleSupport, 0.1, bad); }),
            "SwingFootTrajectory: swing_height_profile = fast (expected knots or half_swing)");
}

// half_swing touches down at rest (the paper's code: zero vertical velocity and acceleration at
// touchdown), whatever the shape and the rise: the returned vertical velocity and acceleration
// vanish at T (and at the apex, T/2), and, independently of the returned derivatives, the height
// itself meets the landing height to third order: |z(T - h) - z1| <= 10 |z_apex - z1| (h / (T/2))³,
// the rest-to-rest quintic's leading term, on h from 1 ms to 100 ms.
TEST(SwingFootTrajectory, HalfSwingTouchesDownAtRest) {
  constexpr double kEndRateTol = 1e-9;  // as EndpointsAreExactAndAtRest
  SwingFootConfig config;
  config.swing_height_profile = "half_swing";
  const double T2 = 0.5 * kSingleSupport;
  for (const SwingFootShape& shape : kShapes)
  for (const Case& c : randomCases(50)) {
    // About a pivot off the centre the origin rises l |sin θ| over the height law
    // (ClearEdgePivotKeepsTheToeOffTheFloor).
    if (shape.edge_half_length_m > 0.0) continue;
    const SwingFootTrajectory trajectory(c.takeoff, c.landing, kSingleSupport, c.swing_height_m, config, shape);
    const double z1 = c.landing.translation().z();
    const double descent = std::abs(trajectory.apexHeight_W_m() - z1);
    for (const double t : {T2, kSingleSupport}) {
      SCOPED_TRACE("t = " + std::to_string(t));
      const SwingFootState s = trajectory.evaluate(t);
      EXPECT_LT(std::abs(s.velocity_W.z()), kEndRateTol);
      EXPECT_LT(std::abs(s.acceleration_W.z()), kEndRateTol);
    }
    for (double h = 1e-3; h <= 0.1 + 1e-12; h *= 1.5) {
      const double dz = trajectory.evaluate(kSingleSupport - h).pose_W.translation().z() - z1;
      EXPECT_GE(dz, -kExactTol) << "h = " << h;  // above the landing height
      EXPECT_LE(dz, 10.0 * descent * std::pow(h / T2, 3) + kExactTol) << "h = " << h;
    }
  }
}
// Takeoff offset and pitch: at the end of the takeoff phase the sole has moved by the offset
// along the takeoff sole's x axis and is pitched by the takeoff pitch about its y axis; it is
// flat again at the apex, pitched by the landing pitch at the start of landing, and lands exactly.
TEST(SwingFootTrajectory, TakeoffOffsetAndPitch) {
  SwingFootShape shape;
  shape.takeoff_offset_m = -0.03;
  shape.takeoff_pitch_rad = 0.6;
  shape.landing_pitch_rad = -0.1;
  const Eigen::Isometry3d takeoff = pose(0.1, 0.2, 0.0, 0.3), landing = pose(0.34, 0.2, 0.185, 0.3);
  const SwingFootTrajectory trajectory(takeoff, landing, kSingleSupport, 0.24, SwingFootConfig{}, shape);
  const auto& knots = trajectory.knotTimes_s();
  const SwingFootState end_of_takeoff = trajectory.evaluate(knots[1]);
  const Eigen::Vector3d expected_xy =
      takeoff.translation() - 0.03 * Eigen::Vector3d(std::cos(0.3), std::sin(0.3), 0.0);
  EXPECT_TRUE(end_of_takeoff.pose_W.translation().head<2>().isApprox(expected_xy.head<2>(), kExactTol));
  EXPECT_TRUE(end_of_takeoff.pose_W.linear().isApprox(
      takeoff.linear() * Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()).toRotationMatrix(), kExactTol));
  // Toe down: the sole's x axis points below the horizontal.
  EXPECT_LT(end_of_takeoff.pose_W.linear().col(0).z(), -0.5);
  const SwingFootState apex = trajectory.evaluate(knots[2]);
  EXPECT_NEAR(apex.pose_W.linear().col(0).z(), 0.0, kExactTol);
  const SwingFootState landing_start = trajectory.evaluate(knots[3]);
  EXPECT_TRUE(landing_start.pose_W.linear().isApprox(
      landing.linear() * Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitY()).toRotationMatrix(), kExactTol));
  EXPECT_TRUE(trajectory.evaluate(kSingleSupport).pose_W.isApprox(landing, kExactTol));
}

// Pitched about the sole centre, one foot per tread's slow lift (2.0 s single support, apex two
// 0.10 m rises + 0.055 m) lowers the toe of the 0.6 rad takeoff pitch 17.7 mm below the floor it
// leaves. With clear_edge the toe stays at or above the floor and touches it (the least pivot
// distance that does), the heel of the landing pitch likewise over the landing height; the
// orientation is the centre-pitched one, and about the paper's 0.185 m rises and timing the pivot
// is nearer the centre.
TEST(SwingFootTrajectory, ClearEdgePivotKeepsTheToeOffTheFloor) {
  constexpr double kHalfSole = 0.112, kSingleSupportOneFoot = 2.0;
  SwingFootShape centre{-0.03, 0.6, -0.1}, edge = centre;
  edge.edge_half_length_m = kHalfSole;
  const Eigen::Isometry3d takeoff = pose(0.1, -0.1, 0.0, 0.2), landing = pose(0.7, -0.1, 0.2, 0.25);
  const SwingFootTrajectory by_centre(takeoff, landing, kSingleSupportOneFoot, 0.255, {}, centre);
  const SwingFootTrajectory by_edge(takeoff, landing, kSingleSupportOneFoot, 0.255, {}, edge);
  const auto& knots = by_centre.knotTimes_s();
  double centre_toe = 1.0, edge_toe = 1.0, edge_heel = 1.0, centre_heel = 1.0;
  for (double t = 0.0; t <= kSingleSupportOneFoot; t += 1e-4) {
    const Eigen::Isometry3d c = by_centre.evaluate(t).pose_W, e = by_edge.evaluate(t).pose_W;
    EXPECT_TRUE(e.linear().isApprox(c.linear(), kExactTol)) << t;
    const Eigen::Vector3d toe(kHalfSole, 0.0, 0.0), heel(-kHalfSole, 0.0, 0.0);
    if (t < knots[2]) {
      centre_toe = std::min(centre_toe, (c * toe).z());
      edge_toe = std::min(edge_toe, (e * toe).z());
    } else {
      centre_heel = std::min(centre_heel, (c * heel).z() - 0.2);
      edge_heel = std::min(edge_heel, (e * heel).z() - 0.2);
    }
  }
  EXPECT_LT(centre_toe, -0.0175);
  EXPECT_GE(edge_toe, -1e-5);  // the 1 ms grid of the pivot's maximum
  EXPECT_LT(edge_toe, 1e-4);   // the least pivot: the toe touches
  EXPECT_LT(centre_heel, -1e-3);
  EXPECT_GE(edge_heel, -1e-5);
  // Further from the centre than needed the toe would rise above the floor: the pivot's offset at
  // the end of takeoff is below the full half sole's l sin θ (here 0.080 of 0.112 m).
  const double lift_offset = (by_edge.evaluate(knots[1]).pose_W.translation() -
                              by_centre.evaluate(knots[1]).pose_W.translation()).z();
  EXPECT_GT(lift_offset, 0.07 * std::sin(0.6));
  EXPECT_LT(lift_offset, 0.09 * std::sin(0.6));
}

TEST(SwingFootTrajectory, AirbusSwingsClearTheNosings) {
  expectClearsStairs(StairGeometry{}, GaitConfig{});
}

TEST(SwingFootTrajectory, OneFootPerTreadSwingsClearTheNosings) {
  GaitConfig gait;
  gait.stair_mode = StairMode::kOneFootPerTread;
  gait.swing_height_m = 0.45;  // two risers of 0.185 m plus 8 cm
  expectClearsStairs(StairGeometry{}, gait);
}

TEST(SwingFootTrajectory, EvaluateDoesNotAllocate) {
  if (!testing::AllocationScope::supported()) GTEST_SKIP() << "allocation counting needs glibc";
  const Case c = randomCases(1).front();
  const SwingFootTrajectory trajectory(c.takeoff, c.landing, kSingleSupport, c.swing_height_m);
  double sum = 0.0;
  testing::AllocationScope scope;
  for (double t = 0.0; t <= kSingleSupport; t += 0.005) {
    sum += trajectory.evaluate(t).velocity_W.norm();
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_GT(sum, 0.0);
  // The counter itself works: it sees operator new and Eigen's malloc.
  const std::vector<double> copy(3, sum);
  const long after_copy = scope.count();
  EXPECT_GE(after_copy, 1);
  const Eigen::VectorXd probe_eigen = Eigen::VectorXd::Zero(100);
  EXPECT_GE(scope.count(), after_copy + 1);
}

TEST(SwingFootTrajectory, DefaultConstructedHoldsTheIdentity) {
  const SwingFootTrajectory trajectory;
  const SwingFootState s = trajectory.evaluate(0.3);
  EXPECT_TRUE(s.pose_W.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(s.velocity_W.norm(), 0.0);
  EXPECT_EQ(trajectory.duration_s(), 0.0);
}

TEST(SwingFootTrajectory, BadInputIsRejectedWithItsValue) {
  const Eigen::Isometry3d a = pose(0, 0, 0), b = pose(0.24, 0, 0.185);
  EXPECT_EQ(thrownMessage([&] { SwingFootTrajectory(a, b, 0.0, 0.24); }),
            "SwingFootTrajectory: duration_s = 0.000000");
  EXPECT_EQ(thrownMessage([&] { SwingFootTrajectory(a, b, 0.5, 0.24); }),
            "SwingFootTrajectory: takeoff_duration_s + landing_duration_s = 0.520000 is not "
            "below duration_s = 0.500000");
  EXPECT_EQ(thrownMessage([&] { SwingFootTrajectory(a, b, 1.4, 0.1); }),
            "SwingFootTrajectory: swing_height_m = 0.100000 does not exceed the height "
            "difference 0.185000");
  SwingFootConfig config;
  config.landing_height_ratio = 1.0;
  EXPECT_EQ(thrownMessage([&] { SwingFootTrajectory(a, b, 1.4, 0.24, config); }),
            "SwingFootTrajectory: landing_height_ratio = 1.000000");
}

}  // namespace
}  // namespace stairlab
