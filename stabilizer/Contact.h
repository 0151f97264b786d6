// A planned foot contact: where a sole rests in W, how large it is and which foot it belongs to.
// The footstep plan is a sequence of these; the wrench cone and support polygons read them.
#pragma once

#include <string_view>

#include <Eigen/Geometry>

namespace stairlab {

enum class Foot { kLeft, kRight };

inline Foot otherFoot(Foot foot) { return foot == Foot::kLeft ? Foot::kRight : Foot::kLeft; }

inline const char* toString(Foot foot) { return foot == Foot::kLeft ? "left" : "right"; }

// Parses "left" / "right"; returns false (and leaves `foot` unchanged) on anything else.
inline bool parse(std::string_view text, Foot& foot) {
  if (text == "left") {
    foot = Foot::kLeft;
    return true;
  }
  if (text == "right") {
    foot = Foot::kRight;
    return true;
  }
  return false;
}

struct Contact {
  // Sole frame in W: origin at the sole centre on the sole's bottom surface, z along the contact
  // normal (into the robot), x forward along the foot.
  Eigen::Isometry3d pose_W = Eigen::Isometry3d::Identity();
  double half_length_m = 0.112;  // X: half extent of the sole along its x axis [m] (HRP-4 sole)
  double half_width_m = 0.065;   // Y: half extent of the sole along its y axis [m]
  double friction = 0.7;         // Coulomb coefficient mu [-]
  int surface_id = 0;            // 0 = ground, k = k-th stair tread (the top landing is tread n)
  Foot foot = Foot::kLeft;
};

}  // namespace stairlab
