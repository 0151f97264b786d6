#include "stabilizer/SwingFootTrajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stairlab {
namespace {

struct Derivatives {
  double p = 0.0;
  double v = 0.0;
  double a = 0.0;
};

void requirePositive(const char* name, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw std::invalid_argument(std::string("SwingFootTrajectory: ") + name + " = " +
                                std::to_string(value));
  }
}

void requireRatio(const char* name, double value) {
  if (!(value >= 0.0 && value < 1.0)) {
    throw std::invalid_argument(std::string("SwingFootTrajectory: ") + name + " = " +
                                std::to_string(value));
  }
}

// Slope-preserving knot velocity: harmonic mean of same-sign slopes, zero at an extremum.
double knotVelocity(double slope_before, double slope_after) {
  if (slope_before * slope_after <= 0.0) {
    return 0.0;
  }
  return 2.0 * slope_before * slope_after / (slope_before + slope_after);
}

// The quintic type is private to SwingFootTrajectory, hence the templates.
template <class Q>
Q hermiteQuintic(double t0, double h, const Derivatives& a, const Derivatives& b) {
  // Coefficients of the quintic on [0, h] with (p, v, a) = a at 0 and b at h.
  Q q;
  q.t0 = t0;
  q.h = h;
  const double h2 = h * h;
  const double h3 = h2 * h;
  const double dp = b.p - a.p;
  q.c[0] = a.p;
  q.c[1] = a.v;
  q.c[2] = 0.5 * a.a;
  q.c[3] = (20.0 * dp - (8.0 * b.v + 12.0 * a.v) * h - (3.0 * a.a - b.a) * h2) / (2.0 * h3);
  q.c[4] = (-30.0 * dp + (14.0 * b.v + 16.0 * a.v) * h + (3.0 * a.a - 2.0 * b.a) * h2) /
           (2.0 * h3 * h);
  q.c[5] = (12.0 * dp - 6.0 * (b.v + a.v) * h - (a.a - b.a) * h2) / (2.0 * h3 * h2);
  return q;
}

template <class Q>
Derivatives evalQuintic(const Q& q, double t) {
  const double x = std::clamp(t - q.t0, 0.0, q.h);
  const auto& c = q.c;
  Derivatives d;
  d.p = c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5]))));
  d.v = c[1] + x * (2.0 * c[2] + x * (3.0 * c[3] + x * (4.0 * c[4] + x * 5.0 * c[5])));
  d.a = 2.0 * c[2] + x * (6.0 * c[3] + x * (12.0 * c[4] + x * 20.0 * c[5]));
  return d;
}

}  // namespace

SwingFootShape swingFootShape(const SwingFootConfig& config, Foot foot, double sole_half_length_m) {
  SwingFootShape shape;
  shape.edge_half_length_m = config.takeoff_pitch_pivot == "clear_edge" ? sole_half_length_m : 0.0;
  shape.takeoff_offset_m = foot == Foot::kLeft ? config.takeoff_offset_left_m : config.takeoff_offset_right_m;
  shape.takeoff_pitch_rad = foot == Foot::kLeft ? config.takeoff_pitch_left_rad : config.takeoff_pitch_right_rad;
  shape.landing_pitch_rad = config.landing_pitch_rad;
  return shape;
}

SwingFootTrajectory::SwingFootTrajectory() = default;

SwingFootTrajectory::SwingFootTrajectory(const Eigen::Isometry3d& takeoff_W,
                                         const Eigen::Isometry3d& landing_W, double duration_s,
                                         double swing_height_m, const SwingFootConfig& config,
                                         const SwingFootShape& shape) {
  requirePositive("duration_s", duration_s);
  requirePositive("takeoff_duration_s", config.takeoff_duration_s);
  requirePositive("landing_duration_s", config.landing_duration_s);
  if (!(config.takeoff_duration_s + config.landing_duration_s < duration_s)) {
    throw std::invalid_argument(
        "SwingFootTrajectory: takeoff_duration_s + landing_duration_s = " +
        std::to_string(config.takeoff_duration_s + config.landing_duration_s) +
        " is not below duration_s = " + std::to_string(duration_s));
  }
  requireRatio("takeoff_height_ratio", config.takeoff_height_ratio);
  requireRatio("landing_height_ratio", config.landing_height_ratio);
  if (!(std::isfinite(shape.edge_half_length_m) && shape.edge_half_length_m >= 0.0)) {
    throw std::invalid_argument("SwingFootTrajectory: edge_half_length_m = " +
                                std::to_string(shape.edge_half_length_m));
  }
  const Eigen::Vector3d p0 = takeoff_W.translation();
  const Eigen::Vector3d p1 = landing_W.translation();
  if (!(std::isfinite(swing_height_m) && swing_height_m > std::abs(p1.z() - p0.z()))) {
    throw std::invalid_argument("SwingFootTrajectory: swing_height_m = " +
                                std::to_string(swing_height_m) +
                                " does not exceed the height difference " +
                                std::to_string(std::abs(p1.z() - p0.z())));
  }

  const double t1 = config.takeoff_duration_s;
  const double t3 = duration_s - config.landing_duration_s;
  knots_s_ = {0.0, t1, 0.5 * (t1 + t3), t3, duration_s};
  apex_z_W_m_ = std::min(p0.z(), p1.z()) + swing_height_m;

  std::array<double, 5> z = {
      p0.z(), p0.z() + config.takeoff_height_ratio * (apex_z_W_m_ - p0.z()), apex_z_W_m_,
      p1.z() + config.landing_height_ratio * (apex_z_W_m_ - p1.z()), p1.z()};
  std::array<double, 4> slope{};
  for (int k = 0; k < 4; ++k) {
    slope[k] = (z[k + 1] - z[k]) / (knots_s_[k + 1] - knots_s_[k]);
  }
  std::array<Derivatives, 5> knot{};
  for (int k = 0; k < 5; ++k) {
    knot[k].p = z[k];
  }
  for (int k = 1; k < 4; ++k) {
    knot[k].v = (k == 2) ? 0.0 : knotVelocity(slope[k - 1], slope[k]);
    knot[k].a = 2.0 * (slope[k] - slope[k - 1]) / (knots_s_[k + 1] - knots_s_[k - 1]);
  }
  for (int k = 0; k < 4; ++k) {
    height_[k] = hermiteQuintic<Quintic>(knots_s_[k], knots_s_[k + 1] - knots_s_[k], knot[k],
                                         knot[k + 1]);
  }
  if (config.swing_height_profile == "half_swing") {
    half_swing_height_ = true;
    const double half = 0.5 * duration_s;
    half_height_[0] = hermiteQuintic<Quintic>(0.0, half, Derivatives{p0.z(), 0.0, 0.0}, Derivatives{apex_z_W_m_, 0.0, 0.0});
    half_height_[1] = hermiteQuintic<Quintic>(half, half, Derivatives{apex_z_W_m_, 0.0, 0.0}, Derivatives{p1.z(), 0.0, 0.0});
  } else if (config.swing_height_profile != "knots") {
    throw std::invalid_argument("SwingFootTrajectory: swing_height_profile = " + config.swing_height_profile +
                                " (expected knots or half_swing)");
  }
  const Derivatives rest0{0.0, 0.0, 0.0}, rest1{1.0, 0.0, 0.0};
  takeoff_law_ = hermiteQuintic<Quintic>(0.0, t1, rest0, rest1);
  time_law_ = hermiteQuintic<Quintic>(t1, t3 - t1, rest0, rest1);
  const std::array<double, 5> pitch = {0.0, shape.takeoff_pitch_rad, 0.0, shape.landing_pitch_rad, 0.0};
  for (int k = 0; k < 4; ++k) {
    pitch_[k] = hermiteQuintic<Quintic>(knots_s_[k], knots_s_[k + 1] - knots_s_[k], Derivatives{pitch[k], 0.0, 0.0},
                                        Derivatives{pitch[k + 1], 0.0, 0.0});
  }

  if (shape.edge_half_length_m > 0.0) {
    // The least pivot distance that keeps the lowered edge off its contact's height, sampled.
    const double e = shape.edge_half_length_m;
    const int samples = static_cast<int>(std::ceil(duration_s / 1e-3));
    for (int i = 1; i < samples; ++i) {
      const double t = duration_s * i / samples;
      int piece = 0;
      while (piece < 3 && t >= knots_s_[piece + 1]) ++piece;
      const double theta = evalQuintic(pitch_[piece], t).p;
      const double z = !half_swing_height_ ? evalQuintic(height_[piece], t).p
                                           : evalQuintic(half_height_[t < 0.5 * duration_s ? 0 : 1], t).p;
      const double sn = std::abs(std::sin(theta));
      if (sn < 1e-12) continue;
      if (t < knots_s_[2]) takeoff_pivot_m_ = std::max(takeoff_pivot_m_, e - (z - p0.z()) / sn);
      else landing_pivot_m_ = std::max(landing_pivot_m_, e - (z - p1.z()) / sn);
    }
    takeoff_pivot_m_ = std::min(takeoff_pivot_m_, e);
    landing_pivot_m_ = std::min(landing_pivot_m_, e);
  }

  start_W_ = p0;
  Eigen::Vector3d forward = takeoff_W.linear().col(0);
  forward.z() = 0.0;
  offset_W_ = forward.norm() > 0.0 ? Eigen::Vector3d(shape.takeoff_offset_m * forward.normalized())
                                   : Eigen::Vector3d::Zero();
  displacement_W_ = p1 - p0 - offset_W_;
  displacement_W_.z() = 0.0;
  start_rotation_W_ = takeoff_W.linear();
  const Eigen::AngleAxisd delta(start_rotation_W_.transpose() * landing_W.linear());
  rotation_angle_rad_ = delta.angle();
  rotation_axis_W_ = start_rotation_W_ * delta.axis();
}

SwingFootState SwingFootTrajectory::evaluate(double t_s) const {
  const double t = std::clamp(t_s, 0.0, knots_s_[4]);
  int piece = 0;
  while (piece < 3 && t >= knots_s_[piece + 1]) {
    ++piece;
  }
  const Derivatives z = !half_swing_height_ ? evalQuintic(height_[piece], t)
                                             : evalQuintic(half_height_[t < 0.5 * knots_s_[4] ? 0 : 1], t);
  const Derivatives theta = evalQuintic(pitch_[piece], t);
  Derivatives s, st;
  if (t >= knots_s_[3]) {
    s.p = 1.0;
  } else if (t > knots_s_[1]) {
    s = evalQuintic(time_law_, t);
  }
  if (t >= knots_s_[1]) {
    st.p = 1.0;
  } else {
    st = evalQuintic(takeoff_law_, t);
  }

  SwingFootState state;
  state.pose_W.translation() = start_W_ + st.p * offset_W_ + s.p * displacement_W_;
  state.pose_W.translation().z() = z.p;
  state.velocity_W = st.v * offset_W_ + s.v * displacement_W_;
  state.velocity_W.z() = z.v;
  state.acceleration_W = st.a * offset_W_ + s.a * displacement_W_;
  state.acceleration_W.z() = z.a;
  // R = A(t) Ry(θ): ω = ω_A + θ̇ y, α = α_A + ω_A × θ̇ y + θ̈ y with y = A e_y, the sole's y axis.
  const Eigen::Matrix3d A =
      Eigen::AngleAxisd(s.p * rotation_angle_rad_, rotation_axis_W_).toRotationMatrix() * start_rotation_W_;
  const Eigen::Vector3d y_W = A.col(1);
  const Eigen::Vector3d omega_A = (s.v * rotation_angle_rad_) * rotation_axis_W_;
  state.pose_W.linear() = A * Eigen::AngleAxisd(theta.p, Eigen::Vector3d::UnitY()).toRotationMatrix();
  state.angular_velocity_W = omega_A + theta.v * y_W;
  const Eigen::Vector3d alpha_A = (s.a * rotation_angle_rad_) * rotation_axis_W_;
  state.angular_acceleration_W = alpha_A + omega_A.cross(theta.v * y_W) + theta.a * y_W;
  const double l = (t < knots_s_[2] ? takeoff_pivot_m_ : landing_pivot_m_) * (theta.p > 0.0 ? 1.0 : -1.0);
  if (l != 0.0) {
    // Pivot at the edge the pitch lowers: u = r - Ry(θ) r in the frame A, r = (l sign θ, 0, 0),
    // i.e. u = l (sign θ (1 - cos θ), 0, |sin θ|), and its time derivatives through θ.
    const double c = std::cos(theta.p), sn = std::sin(theta.p);
    const Eigen::Vector3d u(l * (1.0 - c), 0.0, l * sn);
    const Eigen::Vector3d du_dtheta(l * sn, 0.0, l * c);
    const Eigen::Vector3d d2u_dtheta2(l * c, 0.0, -l * sn);
    const Eigen::Vector3d u_W = A * u;
    const Eigen::Vector3d du_W = A * (du_dtheta * theta.v);
    const Eigen::Vector3d d2u_W = A * (du_dtheta * theta.a + d2u_dtheta2 * (theta.v * theta.v));
    state.pose_W.translation() += u_W;
    state.velocity_W += omega_A.cross(u_W) + du_W;
    state.acceleration_W +=
        alpha_A.cross(u_W) + omega_A.cross(omega_A.cross(u_W)) + 2.0 * omega_A.cross(du_W) + d2u_W;
  }
  return state;
}

}  // namespace stairlab
