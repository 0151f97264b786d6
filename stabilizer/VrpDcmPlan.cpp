#include "stabilizer/VrpDcmPlan.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stairlab {
namespace {

Eigen::Vector3d centre(const FootstepPlan& plan, int i) { return plan.contacts[i].pose_W.translation(); }

Eigen::Vector3d lerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) { return a + s * (b - a); }

// The reference ZMP line of the plan at one phase and progress (WalkingController's z_ideal).
Eigen::Vector3d referenceZmp(const FootstepPlan& plan, const GaitPhase& phase) {
  const int last = static_cast<int>(plan.contacts.size()) - 1;
  switch (phase.kind) {
    case PhaseKind::kSingleSupport:
      return centre(plan, phase.support_contact);
    case PhaseKind::kInitialDoubleSupport: {
      const Eigen::Vector3d mid = 0.5 * (centre(plan, 0) + centre(plan, 1));
      return plan.numSteps() > 0 ? lerp(mid, centre(plan, 1), phase.progress) : mid;
    }
    case PhaseKind::kDoubleSupport:
      return lerp(centre(plan, phase.step), centre(plan, phase.step + 1), phase.progress);
    case PhaseKind::kFinalDoubleSupport:
      return lerp(centre(plan, last - 1), 0.5 * (centre(plan, last - 1) + centre(plan, last)), phase.progress);
  }
  return centre(plan, 0);
}

// State of a segment whose VRP is linear, at τ = t − start in [0, ∞) (closed form, see the header).
VrpDcmState linearSegmentState(const VrpDcmSegment& seg, double b, double tau) {
  const double T = seg.end_s - seg.start_s;
  const Eigen::Vector3d slope = (seg.vrp_end_W - seg.vrp_start_W) / T;
  const Eigen::Vector3d K = seg.dcm_end_W - seg.vrp_end_W - b * slope;
  const Eigen::Vector3d D = seg.com_start_W - seg.vrp_start_W - 0.5 * std::exp(-T / b) * K;
  const double e1 = std::exp((tau - T) / b);
  const double e2 = std::exp(-tau / b);
  VrpDcmState s;
  s.vrp_W = seg.vrp_start_W + tau * slope;
  s.dcm_W = s.vrp_W + b * slope + e1 * K;
  s.dcmd_W = slope + (e1 / b) * K;
  s.com_W = s.vrp_W + (0.5 * e1) * K + e2 * D;
  s.comd_W = slope + (0.5 * e1 / b) * K - (e2 / b) * D;
  s.comdd_W = ((0.5 * e1) * K + e2 * D) / (b * b);
  return s;
}

// The first segment: cubic DCM from rest, VRP v = ξ − b ξ̇, CoM from the polynomial particular
// solution c_p = ξ − b ξ̇ + b² ξ̈ − b³ ξ⃛ of ċ = (ξ − c)/b plus its homogeneous part.
VrpDcmState cubicSegmentState(const VrpDcmSegment& seg, double b, double tau) {
  const Eigen::Vector3d* a = seg.dcm_poly;
  auto particular = [&](double t) {
    const Eigen::Vector3d xi = a[0] + t * (a[1] + t * (a[2] + t * a[3]));
    const Eigen::Vector3d xid = a[1] + t * (2.0 * a[2] + t * 3.0 * a[3]);
    const Eigen::Vector3d xidd = 2.0 * a[2] + t * 6.0 * a[3];
    const Eigen::Vector3d xiddd = 6.0 * a[3];
    return Eigen::Vector3d(xi - b * xid + (b * b) * xidd - (b * b * b) * xiddd);
  };
  const Eigen::Vector3d D = seg.com_start_W - particular(0.0);
  VrpDcmState s;
  s.dcm_W = a[0] + tau * (a[1] + tau * (a[2] + tau * a[3]));
  s.dcmd_W = a[1] + tau * (2.0 * a[2] + tau * 3.0 * a[3]);
  s.vrp_W = s.dcm_W - b * s.dcmd_W;
  s.com_W = particular(tau) + std::exp(-tau / b) * D;
  s.comd_W = (s.dcm_W - s.com_W) / b;
  s.comdd_W = (s.dcmd_W - s.comd_W) / b;
  return s;
}

VrpDcmState segmentState(const VrpDcmSegment& seg, double b, double tau) {
  return seg.cubic ? cubicSegmentState(seg, b, tau) : linearSegmentState(seg, b, tau);
}

}  // namespace

Eigen::Vector3d referenceVrpAt(const FootstepPlan& plan, double vrp_height_m, double t_s) {
  Eigen::Vector3d v = referenceZmp(plan, phaseAt(plan, t_s));
  v.z() += vrp_height_m;
  return v;
}

VrpDcmPlan makeVrpDcmPlan(const FootstepPlan& plan, double vrp_height_m, double gravity_mps2) {
  if (!(vrp_height_m > 0.0) || !std::isfinite(vrp_height_m))
    throw std::invalid_argument("makeVrpDcmPlan: vrp_height_m = " + std::to_string(vrp_height_m));
  if (!(gravity_mps2 > 0.0) || !std::isfinite(gravity_mps2))
    throw std::invalid_argument("makeVrpDcmPlan: gravity_mps2 = " + std::to_string(gravity_mps2));
  if (plan.numPhases() < 1 || plan.contacts.size() < 2)
    throw std::invalid_argument("makeVrpDcmPlan: phases = " + std::to_string(plan.numPhases()));
  VrpDcmPlan out;
  out.vrp_height_m = vrp_height_m;
  out.b_s = std::sqrt(vrp_height_m / gravity_mps2);
  const double b = out.b_s;
  const int n = plan.numPhases();
  out.segments.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    VrpDcmSegment& seg = out.segments[static_cast<std::size_t>(k)];
    seg.start_s = k == 0 ? 0.0 : plan.phase_end_s[k - 1];
    seg.end_s = plan.phase_end_s[k];
    GaitPhase phase = phaseAt(plan, seg.start_s);
    phase.progress = 0.0;
    seg.vrp_start_W = referenceZmp(plan, phase) + Eigen::Vector3d(0.0, 0.0, vrp_height_m);
    phase.progress = 1.0;
    seg.vrp_end_W = referenceZmp(plan, phase) + Eigen::Vector3d(0.0, 0.0, vrp_height_m);
  }
  out.final_vrp_W = out.segments.back().vrp_end_W;
  // Backward: the DCM rests on the final VRP at the end; each earlier boundary from the closed form.
  Eigen::Vector3d dcm_next = out.final_vrp_W;
  for (int k = n - 1; k >= 0; --k) {
    VrpDcmSegment& seg = out.segments[static_cast<std::size_t>(k)];
    seg.dcm_end_W = dcm_next;
    const double T = seg.end_s - seg.start_s;
    const Eigen::Vector3d slope = (seg.vrp_end_W - seg.vrp_start_W) / T;
    dcm_next = seg.vrp_start_W + b * slope + std::exp(-T / b) * (seg.dcm_end_W - seg.vrp_end_W - b * slope);
  }
  out.segments.front().cubic = true;
  startVrpDcmPlan(out, out.segments.front().vrp_start_W);
  return out;
}

void startVrpDcmPlan(VrpDcmPlan& plan, const Eigen::Vector3d& com_W) {
  assert(!plan.segments.empty());
  const double b = plan.b_s;
  VrpDcmSegment& first = plan.segments.front();
  const double T = first.end_s - first.start_s;
  // Hermite cubic: ξ(0) = c, ξ̇(0) = 0; ξ(T), ξ̇(T) = (ξ(T) − v(T)) / b those of the backward plan.
  const Eigen::Vector3d p0 = com_W;
  const Eigen::Vector3d p1 = first.dcm_end_W;
  const Eigen::Vector3d m1 = (first.dcm_end_W - first.vrp_end_W) / b;
  first.dcm_poly[0] = p0;
  first.dcm_poly[1].setZero();
  first.dcm_poly[2] = (3.0 * (p1 - p0) - T * m1) / (T * T);
  first.dcm_poly[3] = (2.0 * (p0 - p1) + T * m1) / (T * T * T);
  first.com_start_W = com_W;
  // Forward: the CoM at each boundary.
  for (std::size_t k = 0; k < plan.segments.size(); ++k) {
    const VrpDcmSegment& seg = plan.segments[k];
    const Eigen::Vector3d com_end = segmentState(seg, b, seg.end_s - seg.start_s).com_W;
    if (k + 1 < plan.segments.size()) {
      plan.segments[k + 1].com_start_W = com_end;
    } else {
      plan.final_com_W = com_end;
    }
  }
}

VrpDcmState vrpDcmStateAt(const VrpDcmPlan& plan, double t_s) {
  assert(!plan.segments.empty());
  const double b = plan.b_s;
  const double t = std::max(t_s, 0.0);
  const auto it = std::upper_bound(plan.segments.begin(), plan.segments.end(), t,
                                   [](double time, const VrpDcmSegment& seg) { return time < seg.end_s; });
  if (it != plan.segments.end()) return segmentState(*it, b, t - it->start_s);
  // After the plan: ξ = v_end at rest, c → v_end with time constant b.
  const double tau = t - plan.segments.back().end_s;
  const Eigen::Vector3d D = plan.final_com_W - plan.final_vrp_W;
  const double e = std::exp(-tau / b);
  VrpDcmState s;
  s.vrp_W = s.dcm_W = plan.final_vrp_W;
  s.com_W = plan.final_vrp_W + e * D;
  s.comd_W = -(e / b) * D;
  s.comdd_W = (e / (b * b)) * D;
  return s;
}

Eigen::Vector3d zmpOnPlane(const VrpDcmState& state, double plane_z_W, double gravity_mps2) {
  const double fz = state.comdd_W.z() + gravity_mps2;
  assert(fz > 0.0);
  Eigen::Vector3d zmp;
  zmp.head<2>() = state.com_W.head<2>() - ((state.com_W.z() - plane_z_W) / fz) * state.comdd_W.head<2>();
  zmp.z() = plane_z_W;
  return zmp;
}

}  // namespace stairlab
