#include "stabilizer/ContactWrenchCone.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace stairlab {
namespace {

// HRP-4 sole (controller-facts) and the paper's friction coefficient.
constexpr double kX = 0.112;
constexpr double kY = 0.065;
constexpr double kMu = 0.7;
// Rows are evaluated on wrenches of magnitude <= ~1e3; double rounding is ~1e-13 there.
constexpr double kRoundTol = 1e-9;

Eigen::Isometry3d randomPose(std::mt19937& rng, double max_translation_m) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-max_translation_m, max_translation_m);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return X;
}

// Direct evaluation of the closed-form inequalities of Caron et al. 2015 (no matrix).
bool insideClosedForm(const Wrench& w, double X, double Y, double mu) {
  const double tx = w(0), ty = w(1), tz = w(2), fx = w(3), fy = w(4), fz = w(5);
  const double tau_min = -mu * (X + Y) * fz + std::abs(Y * fx - mu * tx) + std::abs(X * fy - mu * ty);
  const double tau_max = mu * (X + Y) * fz - std::abs(Y * fx + mu * tx) - std::abs(X * fy + mu * ty);
  return std::abs(fx) <= mu * fz && std::abs(fy) <= mu * fz && std::abs(tx) <= Y * fz &&
         std::abs(ty) <= X * fz && tau_min <= tz && tz <= tau_max;
}

// Wrench at the sole centre of a unit force along `f` applied at sole point `p`.
Wrench pointForceWrench(const Eigen::Vector3d& p, const Eigen::Vector3d& f) {
  Wrench w;
  w << p.cross(f), f;
  return w;
}

// The 16 generators of the cone: the 4 edges of the linearised friction pyramid
// (|fx|, |fy| <= mu fz) at each of the 4 sole corners. The closed form is exactly their span.
std::vector<Wrench> cornerGenerators(double X, double Y, double mu) {
  std::vector<Wrench> g;
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      for (const double ex : {-1.0, 1.0}) {
        for (const double ey : {-1.0, 1.0}) {
          g.push_back(pointForceWrench({sx * X, sy * Y, 0.0}, {ex * mu, ey * mu, 1.0}));
        }
      }
    }
  }
  return g;
}

// Claim: U w <= 0 is the closed form of the paper's reference [caron2015icra]. Random wrenches
// straddling every boundary must be classified as the direct inequalities classify them, and the
// yaw rows must reproduce tau_min and tau_max as values, not only as signs.
TEST(ContactWrenchCone, RowsMatchClosedFormOnRandomWrenches) {
  const ContactWrenchConeMatrix U = contactWrenchCone(kX, kY, kMu);
  std::mt19937 rng(20190520);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> pressure(-50.0, 800.0);
  int inside = 0;
  int outside = 0;
  constexpr int kSamples = 20000;
  for (int i = 0; i < kSamples; ++i) {
    Wrench w;
    const double fz = pressure(rng);
    const double s = std::abs(fz);
    // Scales 1.1x the bounds so that both sides of every row get sampled; tau_z shrunk because
    // the yaw bound is the tightest one.
    w << 1.1 * kY * s * unit(rng), 1.1 * kX * s * unit(rng), 0.3 * kMu * (kX + kY) * s * unit(rng),
        1.1 * kMu * s * unit(rng), 1.1 * kMu * s * unit(rng), fz;
    const Eigen::Matrix<double, 16, 1> rows = U * w;
    const bool by_matrix = (rows.array() <= 0.0).all();
    const bool by_formula = insideClosedForm(w, kX, kY, kMu);
    // Points within rounding of a face may go either way; none should be that close here.
    if (std::abs(rows.maxCoeff()) > kRoundTol) {
      EXPECT_EQ(by_matrix, by_formula) << "sample " << i << ": " << w.transpose();
    }
    (by_formula ? inside : outside)++;

    const double tx = w(0), ty = w(1), tz = w(2), fx = w(3), fy = w(4);
    const double tau_min = -kMu * (kX + kY) * fz + std::abs(kY * fx - kMu * tx) + std::abs(kX * fy - kMu * ty);
    const double tau_max = kMu * (kX + kY) * fz - std::abs(kY * fx + kMu * tx) - std::abs(kX * fy + kMu * ty);
    EXPECT_NEAR(rows.segment<4>(8).maxCoeff(), tau_min - tz, kRoundTol);
    EXPECT_NEAR(rows.segment<4>(12).maxCoeff(), tz - tau_max, kRoundTol);
    EXPECT_NEAR(rows.segment<2>(0).maxCoeff(), std::abs(fx) - kMu * fz, kRoundTol);
    EXPECT_NEAR(rows.segment<2>(4).maxCoeff(), std::abs(tx) - kY * fz, kRoundTol);
    EXPECT_NEAR(rows.segment<2>(6).maxCoeff(), std::abs(ty) - kX * fz, kRoundTol);
  }
  // The sampling must exercise both outcomes substantially for the test to mean anything.
  EXPECT_GT(inside, kSamples / 20);
  EXPECT_GT(outside, kSamples / 20);
}

// Claim: the cone is the set of wrenches realisable by corner forces inside the friction
// pyramids. Every non-negative combination of corner generators must pass U w <= 0, and every row
// must be a facet: tight (= 0) on at least 5 linearly independent generators.
TEST(ContactWrenchCone, IsSpanOfCornerFrictionPyramids) {
  const ContactWrenchConeMatrix U = contactWrenchCone(kX, kY, kMu);
  const std::vector<Wrench> gens = cornerGenerators(kX, kY, kMu);
  // Generators have unit pressure: row values are O(1).
  constexpr double kGenTol = 1e-12;
  for (const Wrench& g : gens) {
    EXPECT_LE((U * g).maxCoeff(), kGenTol) << g.transpose();
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> weight(0.0, 100.0);
  for (int i = 0; i < 2000; ++i) {
    Wrench w = Wrench::Zero();
    for (const Wrench& g : gens) w += weight(rng) * g;
    EXPECT_LE((U * w).maxCoeff(), kRoundTol) << w.transpose();
  }
  for (int r = 0; r < 16; ++r) {
    Eigen::Matrix<double, 6, Eigen::Dynamic> tight(6, 0);
    for (const Wrench& g : gens) {
      if (std::abs(U.row(r).dot(g)) < kGenTol) {
        tight.conservativeResize(Eigen::NoChange, tight.cols() + 1);
        tight.col(tight.cols() - 1) = g;
      }
    }
    ASSERT_GE(tight.cols(), 5) << "row " << r << " touches too few generators";
    Eigen::FullPivLU<Eigen::MatrixXd> lu(tight);
    lu.setThreshold(1e-9);
    EXPECT_EQ(lu.rank(), 5) << "row " << r << " is not a facet of the generator span";
  }
}

// Claim: w_A = X^* w_B equals the wrench of the same point forces summed directly in frame A.
TEST(ContactWrenchCone, WrenchTransformMatchesPointForceSums) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Isometry3d X_A_B = randomPose(rng, 2.0);
    Wrench w_B = Wrench::Zero();
    Wrench w_A = Wrench::Zero();
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p_B(u(rng), u(rng), u(rng));
      const Eigen::Vector3d f_B(100 * u(rng), 100 * u(rng), 100 * u(rng));
      w_B += pointForceWrench(p_B, f_B);
      w_A += pointForceWrench(X_A_B * p_B, X_A_B.linear() * f_B);
    }
    EXPECT_LT((wrenchTransform(X_A_B) * w_B - w_A).norm(), kRoundTol);
    // Shift-then-rotate gives the same as the 6 x 6 map: rotate into A, then move the point of
    // application from B's origin to A's origin (both expressed in A).
    const Wrench via_helpers = shiftWrench(rotateWrench(X_A_B.linear(), w_B), X_A_B.translation(),
                                           Eigen::Vector3d::Zero());
    EXPECT_LT((via_helpers - w_A).norm(), kRoundTol);
    // Round trip through the inverse.
    EXPECT_LT((wrenchTransform(X_A_B.inverse()) * w_A - w_B).norm(), kRoundTol);
  }
}

// Claim: the transformed cone accepts exactly the same physical wrenches in the new frame.
TEST(ContactWrenchCone, TransformedConeEvaluatesSameRows) {
  const ContactWrenchConeMatrix U_C = contactWrenchCone(kX, kY, kMu);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Isometry3d X_A_C = randomPose(rng, 1.0);
    const ContactWrenchConeMatrix U_A = transformCone(U_C, X_A_C);
    Wrench w_C;
    w_C << 30 * u(rng), 30 * u(rng), 10 * u(rng), 200 * u(rng), 200 * u(rng), 400 * u(rng);
    const Wrench w_A = wrenchTransform(X_A_C) * w_C;
    EXPECT_LT((U_A * w_A - U_C * w_C).cwiseAbs().maxCoeff(), kRoundTol);
  }
}

TEST(ContactWrenchCone, RejectsBadGeometryWithMessage) {
  try {
    contactWrenchCone(-0.1, kY, kMu);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("contactWrenchCone: half_length_m = ", 0), 0u) << e.what();
  }
  EXPECT_THROW(contactWrenchCone(kX, 0.0, kMu), std::invalid_argument);
  EXPECT_THROW(contactWrenchCone(kX, kY, -0.1), std::invalid_argument);
  EXPECT_THROW(contactWrenchCone(kX, kY, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace stairlab
