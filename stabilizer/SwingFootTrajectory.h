// C² swing-foot reference of one single support: a lift (takeoff phase) that may draw the foot
// back and pitch its toe down, as the paper's code does to keep the swing leg off its limits and
// the toe off the riser; an aerial phase over the apex; and a vertical descent onto the landing
// contact (landing phase). Quintic pieces match position, velocity and acceleration at every
// knot; the foot starts and ends at rest.
#pragma once

#include <array>
#include <string>

#include <Eigen/Geometry>

#include "stabilizer/Contact.h"
#include "stabilizer/FieldInfo.h"

namespace stairlab {

struct SwingFootConfig {
  double takeoff_duration_s = 0.42;  // lift with x, y and orientation fixed (controller-facts)
  double landing_duration_s = 0.1;   // vertical descent onto the landing pose (controller-facts)
  // Height gained during takeoff, as a fraction of (apex - takeoff height). 0.9 puts the sole
  // 2.1 cm above an 18.5 cm riser when the foot starts moving forward (project choice).
  double takeoff_height_ratio = 0.9;
  // Height left for the landing phase, as a fraction of (apex - landing height) (project choice).
  double landing_height_ratio = 0.5;
  // Takeoff offset and pitch of each foot (controller-facts: −3 cm and 0.6 rad right, −2 cm left;
  // the left pitch is not given there, the right's is used).
  double takeoff_offset_left_m = -0.02;
  double takeoff_offset_right_m = -0.03;
  double takeoff_pitch_left_rad = 0.6;
  double takeoff_pitch_right_rad = 0.6;
  double landing_pitch_rad = 0.0;  // toe-up pitch before the landing phase (paper's code: 0)
  // Height law: "knots" (the five knots below, with the two ratios), or "half_swing": one
  // rest-to-rest quintic from the takeoff height to the apex over the first half of the single
  // support and one down to the landing height over the second half, the ratios unused (the
  // paper's code, lipm_walking_controller SwingFoot: z independent of the takeoff phase).
  std::string swing_height_profile = "half_swing";
  // Point the sole pitches about: "sole_centre" (the paper's code), or "clear_edge": the point on
  // the sole's x axis nearest the centre that keeps the edge the pitch lowers (the toe for a
  // toe-down pitch, the heel for toe-up) at or above the height that edge leaves (toe) or lands on
  // (heel); about the centre it sinks half a sole length times sin(pitch) (derived in one foot per
  // tread, whose slow lift to a high apex would otherwise press the toe into the floor:
  // runner/experiment/SceneDerivation).
  std::string takeoff_pitch_pivot = "sole_centre";
};

template <class V>
void visitFields(SwingFootConfig& c, V&& v) {
  v("takeoff_duration_s", c.takeoff_duration_s,
    FieldInfo{"s", positive(10.0), "swing takeoff phase: lift, draw back and pitch the foot"});
  v("landing_duration_s", c.landing_duration_s,
    FieldInfo{"s", positive(10.0), "swing landing phase: vertical descent onto the contact"});
  v("takeoff_height_ratio", c.takeoff_height_ratio,
    FieldInfo{"1", unitIntervalOpenAbove(), "share of the climb to the apex done in the takeoff phase"});
  v("landing_height_ratio", c.landing_height_ratio,
    FieldInfo{"1", unitIntervalOpenAbove(), "share of the descent from the apex left to the landing phase"});
  v("takeoff_offset_left_m", c.takeoff_offset_left_m,
    FieldInfo{"m", interval(-0.2, 0.2), "left swing: sagittal shift of the foot during takeoff (< 0: back)"});
  v("takeoff_offset_right_m", c.takeoff_offset_right_m,
    FieldInfo{"m", interval(-0.2, 0.2), "right swing: sagittal shift of the foot during takeoff (< 0: back)"});
  v("takeoff_pitch_left_rad", c.takeoff_pitch_left_rad,
    FieldInfo{"rad", interval(-1.0, 1.0), "left swing: toe-down pitch reached at the end of takeoff"});
  v("takeoff_pitch_right_rad", c.takeoff_pitch_right_rad,
    FieldInfo{"rad", interval(-1.0, 1.0), "right swing: toe-down pitch reached at the end of takeoff"});
  v("landing_pitch_rad", c.landing_pitch_rad,
    FieldInfo{"rad", interval(-1.0, 1.0), "toe-up pitch reached at the start of the landing phase"});
  v("swing_height_profile", c.swing_height_profile,
    FieldInfo{"", oneOf("knots|half_swing"),
              "'knots': height through the takeoff/apex/landing knots and ratios; 'half_swing': rest-to-rest up to the apex at half the single support, then down (paper's code)"});
  v("takeoff_pitch_pivot", c.takeoff_pitch_pivot,
    FieldInfo{"", oneOf("sole_centre|clear_edge"),
              "point the swing sole pitches about: 'sole_centre' (paper's code) or 'clear_edge' (nearest the centre that keeps the toe, or the heel when toe-up, from sinking below its contact's height)"});
}

// Shape of one swing, read from the config for the swinging foot: takeoff offset along the
// takeoff sole's x axis [m], toe-down takeoff pitch and toe-up landing pitch [rad], both about
// the sole frame's y axis: about the sole centre when edge_half_length_m is 0, else about the point
// at most edge_half_length_m ahead of the centre (toe-down) or behind it (toe-up) nearest the centre
// that keeps that edge at or above its contact's height (takeoff_pitch_pivot = clear_edge).
struct SwingFootShape {
  double takeoff_offset_m = 0.0;
  double takeoff_pitch_rad = 0.0;
  double landing_pitch_rad = 0.0;
  double edge_half_length_m = 0.0;
};
// sole_half_length_m: half length of the swinging sole [m], the farthest pivot with
// takeoff_pitch_pivot = clear_edge.
SwingFootShape swingFootShape(const SwingFootConfig& config, Foot foot, double sole_half_length_m);

// Reference of the sole frame (origin at the sole centre on its bottom surface) in W.
struct SwingFootState {
  Eigen::Isometry3d pose_W = Eigen::Isometry3d::Identity();
  Eigen::Vector3d velocity_W = Eigen::Vector3d::Zero();              // of the origin [m/s]
  Eigen::Vector3d acceleration_W = Eigen::Vector3d::Zero();          // of the origin [m/s²]
  Eigen::Vector3d angular_velocity_W = Eigen::Vector3d::Zero();      // [rad/s]
  Eigen::Vector3d angular_acceleration_W = Eigen::Vector3d::Zero();  // [rad/s²]
};

// Knots t0 = 0 < t1 = takeoff end < t2 = apex < t3 = landing start < t4 = duration, with
// t2 = (t1 + t3) / 2. Height (W z of the origin): z0 (takeoff) -> z0 + r_t (z_apex - z0) at t1
// -> z_apex at t2 (zero vertical velocity) -> z1 + r_l (z_apex - z1) at t3 -> z1 (landing), with
// z_apex = min(z0, z1) + swing_height_m, one quintic per interval; interior knot velocities are
// monotonicity-preserving means of the neighbouring slopes, accelerations three-point estimates.
// With swing_height_profile = half_swing the height is instead z0 -> z_apex on [0, T/2] and
// z_apex -> z1 on [T/2, T], each the rest-to-rest quintic law below (the paper's code).
// Horizontal position: on [t0, t1] from p0 to p0 + d, d = takeoff_offset_m times the takeoff
// sole's x axis projected on the ground; on [t1, t3] straight on to p1; each with the
// rest-to-rest quintic time law 10s³ - 15s⁴ + 6s⁵. Orientation R(t) = slerp(R0, R1, s(t)) Ry(θ(t)),
// s(t) the time law of [t1, t3], θ the pitch about the sole's y axis: 0 -> takeoff pitch on
// [t0, t1] -> 0 on [t1, t2] -> landing pitch on [t2, t3] -> 0 on [t3, t4], rest to rest on each.
// With a pivot at distance l from the centre the origin moves further by A (r - Ry(θ) r),
// r = (l sign θ, 0, 0): l (1 - cos θ) along the sole's x axis towards the pivot and l |sin θ| up.
// clear_edge: with e = edge_half_length_m, l = max(0, max_t (e - (z(t) - z_c) / |sin θ(t)|)) capped
// at e, z(t) the height law, separately before the apex t2 (z_c = z0) and after it (z_c = z1), the
// maximum taken on a 1 ms grid.
class SwingFootTrajectory {
 public:
  // Holds the identity pose at rest (duration 0), so owners can default-construct then assign.
  SwingFootTrajectory();
  // duration_s: single-support duration [s]; swing_height_m: apex above the lower of the two
  // poses [m]. Throws std::invalid_argument if durations are not positive and finite, if
  // takeoff + landing >= duration, if a height ratio is outside [0, 1), or if swing_height_m does
  // not exceed the height difference of the two poses.
  SwingFootTrajectory(const Eigen::Isometry3d& takeoff_W, const Eigen::Isometry3d& landing_W,
                      double duration_s, double swing_height_m, const SwingFootConfig& config = {},
                      const SwingFootShape& shape = {});

  // Reference at t_s [s] since takeoff, clamped to [0, duration]. Allocation-free.
  SwingFootState evaluate(double t_s) const;

  double duration_s() const { return knots_s_[4]; }
  double apexHeight_W_m() const { return apex_z_W_m_; }
  // t0 .. t4 as above [s].
  const std::array<double, 5>& knotTimes_s() const { return knots_s_; }

 private:
  // p(t) = sum_k c[k] (t - t0)^k on [t0, t0 + h].
  struct Quintic {
    double t0 = 0.0;
    double h = 1.0;
    std::array<double, 6> c{};
  };

  std::array<double, 5> knots_s_{};
  std::array<Quintic, 4> height_;
  bool half_swing_height_ = false;  // swing_height_profile == "half_swing"
  std::array<Quintic, 2> half_height_;  // z(t) on [0, T/2] and [T/2, T] when half_swing_height_
  std::array<Quintic, 4> pitch_;  // θ(t) [rad]
  Quintic takeoff_law_;  // s_t(t) in [0, 1] on [t0, t1]
  Quintic time_law_;     // s(t) in [0, 1] on [t1, t3]
  Eigen::Vector3d start_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_W_ = Eigen::Vector3d::Zero();        // d, horizontal
  Eigen::Vector3d displacement_W_ = Eigen::Vector3d::Zero();  // landing - (takeoff + d) position
  Eigen::Matrix3d start_rotation_W_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d rotation_axis_W_ = Eigen::Vector3d::UnitZ();  // unit, W
  double rotation_angle_rad_ = 0.0;
  double apex_z_W_m_ = 0.0;
  double takeoff_pivot_m_ = 0.0;  // l before the apex t2 [m]
  double landing_pivot_m_ = 0.0;  // l from t2 [m]
};

}  // namespace stairlab
