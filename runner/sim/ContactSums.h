// The contact part of the ground truth, summed the same way from either engine's contact points:
// per foot the wrench of the world on it, [torque about its sole frame origin; force] in W, and its
// number of points; the first other link touching the world with a nonzero force is named, with
// the point.
#pragma once

#include <Eigen/Dense>

#include "runner/sim/SimFrames.h"
#include "runner/sim/SimWorld.h"

namespace stairlab {

// Zeroes the sums and forgets the non-foot contact.
void clearContacts(GroundTruth& truth);
// Adds one contact point: the world's force `force_W` [N] on sim body `sim_body` at `point_W` [m];
// `left_sole_W`, `right_sole_W` are the sole frame origins [m, W]. Allocates only to name a
// non-foot link.
void addContact(GroundTruth& truth, const RobotModel& sim_model, const SimFrames& frames,
                const Eigen::Vector3d& left_sole_W, const Eigen::Vector3d& right_sole_W, int sim_body,
                const Eigen::Vector3d& point_W, const Eigen::Vector3d& force_W);

}  // namespace stairlab
