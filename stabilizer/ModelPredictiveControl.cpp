#include "stabilizer/ModelPredictiveControl.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace stairlab {

HorizontalComState integrate(const HorizontalComState& s, const Eigen::Vector2d& jerk_W, double dt_s) {
  const double dt2 = dt_s * dt_s;
  const double dt3 = dt2 * dt_s;
  HorizontalComState next;
  next.com_W = s.com_W + dt_s * s.comd_W + (dt2 / 2.0) * s.comdd_W + (dt3 / 6.0) * jerk_W;
  next.comd_W = s.comd_W + dt_s * s.comdd_W + (dt2 / 2.0) * jerk_W;
  next.comdd_W = s.comdd_W + dt_s * jerk_W;
  return next;
}

Eigen::Vector2d zmpOf(const HorizontalComState& s, double omega) {
  return s.com_W - s.comdd_W / (omega * omega);
}

Eigen::Vector2d dcmOf(const HorizontalComState& s, double omega) {
  return s.com_W + s.comd_W / omega;
}

SupportPolygon supportPolygon(const SoleRectangle& sole) {
  const Eigen::Vector2d t(std::cos(sole.yaw_rad), std::sin(sole.yaw_rad));  // contact x axis
  const Eigen::Vector2d b(-t.y(), t.x());                                   // contact y axis
  SupportPolygon p;
  p.num_halfplanes = 4;
  const double half[4] = {sole.half_length_m, sole.half_length_m, sole.half_width_m, sole.half_width_m};
  const Eigen::Vector2d normal[4] = {t, -t, b, -b};
  for (int i = 0; i < 4; ++i) {
    p.normals_W.row(i) = normal[i].transpose();
    p.offsets_m(i) = normal[i].dot(sole.center_W) + half[i];
  }
  return p;
}

namespace {

std::array<Eigen::Vector2d, 4> corners(const SoleRectangle& s) {
  const Eigen::Vector2d t(std::cos(s.yaw_rad), std::sin(s.yaw_rad));
  const Eigen::Vector2d b(-t.y(), t.x());
  const Eigen::Vector2d u = s.half_length_m * t;
  const Eigen::Vector2d v = s.half_width_m * b;
  return {s.center_W + u + v, s.center_W - u + v, s.center_W - u - v, s.center_W + u - v};
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

SupportPolygon supportPolygon(const SoleRectangle& a, const SoleRectangle& b) {
  // Andrew's monotone chain over the 8 corners; collinear and coincident points are dropped so
  // that every halfplane is an actual edge.
  constexpr double kCollinearTol = 1e-12;  // [m^2], cross products of sub-nanometre triangles
  std::array<Eigen::Vector2d, 8> pts;
  const auto ca = corners(a);
  const auto cb = corners(b);
  std::copy(ca.begin(), ca.end(), pts.begin());
  std::copy(cb.begin(), cb.end(), pts.begin() + 4);
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  });
  std::array<Eigen::Vector2d, 16> hull;
  int k = 0;
  for (int i = 0; i < 8; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= kCollinearTol) --k;
    hull[k++] = pts[i];
  }
  for (int i = 6, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= kCollinearTol) --k;
    hull[k++] = pts[i];
  }
  const int num_vertices = k - 1;  // last point repeats the first; vertices are counter-clockwise
  SupportPolygon p;
  p.num_halfplanes = num_vertices;
  for (int i = 0; i < num_vertices; ++i) {
    const Eigen::Vector2d edge = hull[i + 1] - hull[i];
    const Eigen::Vector2d n = Eigen::Vector2d(edge.y(), -edge.x()).normalized();
    p.normals_W.row(i) = n.transpose();
    p.offsets_m(i) = n.dot(hull[i]);
  }
  return p;
}

double polygonViolation(const SupportPolygon& polygon, const Eigen::Vector2d& p_W) {
  double worst = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < polygon.num_halfplanes; ++i) {
    worst = std::max(worst, polygon.normals_W.row(i).dot(p_W) - polygon.offsets_m(i));
  }
  return worst;
}

void MpcPreview::resize(int horizon_steps) {
  zmp_ref_W.setZero(2, horizon_steps);
  com_velocity_ref_W.setZero(2, horizon_steps);
  support.assign(static_cast<std::size_t>(horizon_steps), SupportPolygon{});
}

namespace {

void require(bool ok, const char* key, double value) {
  if (!ok) {
    throw std::invalid_argument(std::string("ModelPredictiveControl: ") + key + " = " +
                                std::to_string(value));
  }
}

}  // namespace

ModelPredictiveControl::ModelPredictiveControl(const MpcConfig& config, double com_height_m,
                                               double gravity_mps2)
    : config_(config), omega_(0.0), N_(config.mpc_horizon_steps) {
  require(config.mpc_sampling_s > 0.0, "mpc_sampling_s", config.mpc_sampling_s);
  require(config.mpc_horizon_steps >= 2, "mpc_horizon_steps", config.mpc_horizon_steps);
  require(config.zmp_weight >= 0.0, "zmp_weight", config.zmp_weight);
  require(config.com_velocity_weight_x >= 0.0, "com_velocity_weight_x", config.com_velocity_weight_x);
  require(config.com_velocity_weight_y >= 0.0, "com_velocity_weight_y", config.com_velocity_weight_y);
  require(config.jerk_weight > 0.0, "jerk_weight", config.jerk_weight);
  require(com_height_m > 0.0, "com_height_m", com_height_m);
  require(gravity_mps2 > 0.0, "gravity_mps2", gravity_mps2);
  omega_ = std::sqrt(gravity_mps2 / com_height_m);

  const int N = N_;
  const double T = config.mpc_sampling_s;
  Eigen::Matrix3d A;
  A << 1.0, T, T * T / 2.0, 0.0, 1.0, T, 0.0, 0.0, 1.0;
  const Eigen::Vector3d B(T * T * T / 6.0, T * T / 2.0, T);
  const Eigen::RowVector3d cz(1.0, 0.0, -1.0 / (omega_ * omega_));
  const Eigen::RowVector3d cv(0.0, 1.0, 0.0);
  const Eigen::RowVector3d cxi(1.0, 1.0 / omega_, 0.0);

  // Sample state s_k = Phi_k s0 + Gamma_k j, built recursively: Phi_k = A Phi_{k-1},
  // Gamma_k = A Gamma_{k-1} + B e_{k-1}'.
  Pz_.setZero(N, 3);
  Uz_.setZero(N, N);
  Pv_.setZero(N, 3);
  Uv_.setZero(N, N);
  Eigen::Matrix3d phi = Eigen::Matrix3d::Identity();
  Eigen::MatrixXd gamma = Eigen::MatrixXd::Zero(3, N);
  for (int k = 1; k <= N; ++k) {
    phi = A * phi;
    gamma = A * gamma;
    gamma.col(k - 1) += B;
    Pz_.row(k - 1) = cz * phi;
    Uz_.row(k - 1) = cz * gamma;
    Pv_.row(k - 1) = cv * phi;
    Uv_.row(k - 1) = cv * gamma;
  }
  pxi_ = cxi * phi;
  uxi_ = cxi * gamma;

  wz_UzT_ = config.zmp_weight * Uz_.transpose();
  wvx_UvT_ = config.com_velocity_weight_x * Uv_.transpose();
  wvy_UvT_ = config.com_velocity_weight_y * Uv_.transpose();

  problem_.resize(2 * N, 4, kMaxSupportHalfplanes * N);
  const Eigen::MatrixXd jerk_term = config.jerk_weight * Eigen::MatrixXd::Identity(N, N);
  const Eigen::MatrixXd zmp_term = config.zmp_weight * Uz_.transpose() * Uz_;
  const Eigen::MatrixXd vel_term = Uv_.transpose() * Uv_;
  problem_.H.topLeftCorner(N, N) = zmp_term + config.com_velocity_weight_x * vel_term + jerk_term;
  problem_.H.bottomRightCorner(N, N) = zmp_term + config.com_velocity_weight_y * vel_term + jerk_term;
  // jerk_weight > 0 makes H positive definite, so the factorisation cannot fail.
  Eigen::LLT<Eigen::MatrixXd> llt(problem_.H);
  L_ = llt.matrixL();

  solver_.reserve(2 * N, 4, kMaxSupportHalfplanes * N);
  solution_.x.setZero(2 * N);
  solution_.lambda_eq.setZero(4);
  solution_.lambda_in.setZero(kMaxSupportHalfplanes * N);
  for (int a = 0; a < 2; ++a) {
    free_zmp_[a].setZero(N);
    residual_zmp_[a].setZero(N);
    residual_vel_[a].setZero(N);
  }
  jerks_W_.setZero(2, N);
  sample_states_.assign(static_cast<std::size_t>(N + 1), HorizontalComState{});
}

// Variables: x = [jerk_x(t_0) .. jerk_x(t_{N-1}), jerk_y(t_0) .. jerk_y(t_{N-1})] (2N, m/s^3);
//   per axis the sample states s_k = (c, c', c'') at t_k = k T follow the triple integrator, and
//   the ZMP z_k = c_k - c''_k / omega^2 is the LIPM's (eq. 3).
// Costs (appendix, "Walking Pattern Generation"), halved so that H = sum of weighted U'U:
//   zmp_weight (1000)                 * sum_k |z_k - z_ref,k|^2
//   com_velocity_weight_{x,y} (10, 10) * sum_k (c'_k - c'_ref,k)^2 per axis
//   jerk_weight (1)                    * sum_k |jerk_k|^2
//   H is constant (block diagonal, one N x N block per axis); only g changes per solve.
// Constraints, in this order:
//   equalities (4): terminal constraint 1, z_N = z_ideal(T), then terminal constraint 2,
//     xi_N = c_N + c'_N / omega = z_ideal(T) (DCM of eq. 4-5), for x then for y;
//   inequalities (kMaxSupportHalfplanes per sample): feasibility, n_i' z_k <= d_i for the
//     halfplanes of the sample's support polygon; unused rows are 0 <= 1.
void ModelPredictiveControl::fillQp(const MpcPreview& p) {
  const int N = N_;
  const Eigen::Vector3d s0[2] = {
      Eigen::Vector3d(p.initial.com_W.x(), p.initial.comd_W.x(), p.initial.comdd_W.x()),
      Eigen::Vector3d(p.initial.com_W.y(), p.initial.comd_W.y(), p.initial.comdd_W.y())};
  const Eigen::MatrixXd* wv_UvT[2] = {&wvx_UvT_, &wvy_UvT_};
  for (int a = 0; a < 2; ++a) {
    free_zmp_[a].noalias() = Pz_ * s0[a];
    residual_zmp_[a] = free_zmp_[a] - p.zmp_ref_W.row(a).transpose();
    residual_vel_[a].noalias() = Pv_ * s0[a];
    residual_vel_[a] -= p.com_velocity_ref_W.row(a).transpose();
    auto g = problem_.g.segment(a * N, N);
    g.noalias() = wz_UzT_ * residual_zmp_[a];
    g.noalias() += *wv_UvT[a] * residual_vel_[a];

    const double z_ideal_T = p.zmp_ref_W(a, N - 1);
    problem_.A_eq.row(2 * a).segment(a * N, N) = Uz_.row(N - 1);
    problem_.b_eq(2 * a) = z_ideal_T - free_zmp_[a](N - 1);
    problem_.A_eq.row(2 * a + 1).segment(a * N, N) = uxi_;
    problem_.b_eq(2 * a + 1) = z_ideal_T - pxi_.dot(s0[a]);
  }

  for (int k = 0; k < N; ++k) {
    const SupportPolygon& poly = p.support[static_cast<std::size_t>(k)];
    for (int i = 0; i < kMaxSupportHalfplanes; ++i) {
      const int r = k * kMaxSupportHalfplanes + i;
      if (i < poly.num_halfplanes) {
        const double nx = poly.normals_W(i, 0);
        const double ny = poly.normals_W(i, 1);
        problem_.A_in.row(r).head(N) = nx * Uz_.row(k);
        problem_.A_in.row(r).tail(N) = ny * Uz_.row(k);
        problem_.b_in(r) = poly.offsets_m(i) - nx * free_zmp_[0](k) - ny * free_zmp_[1](k);
      } else {
        problem_.A_in.row(r).setZero();
        problem_.b_in(r) = 1.0;
      }
    }
  }
}

QpStatus ModelPredictiveControl::solve(const MpcPreview& preview) {
  if (preview.numSteps() != N_ || preview.com_velocity_ref_W.cols() != N_ ||
      static_cast<int>(preview.support.size()) != N_) {
    throw std::invalid_argument("ModelPredictiveControl::solve: preview steps = " +
                                std::to_string(preview.numSteps()) + " (horizon " +
                                std::to_string(N_) + ")");
  }
  for (const SupportPolygon& poly : preview.support) {
    if (poly.num_halfplanes < 0 || poly.num_halfplanes > kMaxSupportHalfplanes) {
      throw std::invalid_argument("ModelPredictiveControl::solve: num_halfplanes = " +
                                  std::to_string(poly.num_halfplanes));
    }
  }
  ++num_solves_;
  fillQp(preview);
  QpStatus status = solver_.solveWithFactor(problem_, L_, solution_);
  if (status == QpStatus::kSolved && !solution_.x.allFinite()) status = QpStatus::kInvalidInput;
  last_status_ = status;
  if (status != QpStatus::kSolved) {
    ++num_failed_solves_;
    return status;
  }
  jerks_W_.row(0) = solution_.x.head(N_).transpose();
  jerks_W_.row(1) = solution_.x.tail(N_).transpose();
  preview_start_time_s_ = preview.start_time_s;
  sample_states_[0] = preview.initial;
  for (int k = 0; k < N_; ++k) {
    sample_states_[k + 1] = integrate(sample_states_[k], jerks_W_.col(k), config_.mpc_sampling_s);
  }
  return status;
}

int ModelPredictiveControl::intervalIndex(double t_s) const {
  // A relative epsilon keeps a time computed as start + k T (up to rounding) in interval k.
  const double u = (t_s - preview_start_time_s_) / config_.mpc_sampling_s;
  const int k = static_cast<int>(std::floor(u + 1e-9));
  return std::clamp(k, 0, N_ - 1);
}

HorizontalComState ModelPredictiveControl::stateAt(double t_s) const {
  const double horizon_s = N_ * config_.mpc_sampling_s;
  const double tau = std::clamp(t_s - preview_start_time_s_, 0.0, horizon_s);
  const int k = intervalIndex(preview_start_time_s_ + tau);
  const double dt = tau - k * config_.mpc_sampling_s;
  return integrate(sample_states_[static_cast<std::size_t>(k)], jerks_W_.col(k), dt);
}

Eigen::Vector2d ModelPredictiveControl::jerkAt(double t_s) const {
  return jerks_W_.col(intervalIndex(t_s));
}

}  // namespace stairlab
