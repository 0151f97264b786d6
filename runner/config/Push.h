// An external force on one link of the simulated robot over a time window, for standing and
// walking push tests (issue 9 §1). Applied at the link's centre of mass, in W, every physics step
// whose start lies in [time_s, time_s + duration_s).
#pragma once

#include <string>

#include <Eigen/Core>

#include "stabilizer/FieldInfo.h"

namespace stairlab {

struct Push {
  double time_s = 0.0;
  double duration_s = 0.1;
  double force_x_n = 0.0;
  double force_y_n = 0.0;
  double force_z_n = 0.0;
  std::string link = "body";  // a body of the simulated robot (URDF link name)

  Eigen::Vector3d force_W() const { return {force_x_n, force_y_n, force_z_n}; }
  // Whether a physics step starting at t_s [s] applies it (1e-12 s of round-off tolerated).
  bool activeAt(double t_s) const { return t_s + 1e-12 >= time_s && t_s + 1e-12 < time_s + duration_s; }
};

template <class V>
void visitFields(Push& c, V&& v) {
  v("time_s", c.time_s, FieldInfo{"s", nonNegative(), "start of the push"});
  v("duration_s", c.duration_s, FieldInfo{"s", nonNegative(), "length of the push"});
  v("force_x_n", c.force_x_n, FieldInfo{"N", {}, "force along W's x axis"});
  v("force_y_n", c.force_y_n, FieldInfo{"N", {}, "force along W's y axis"});
  v("force_z_n", c.force_z_n, FieldInfo{"N", {}, "force along W's z axis"});
  v("link", c.link, FieldInfo{"", {}, "link pushed, at its centre of mass"});
}

}  // namespace stairlab
