// JointSpaceInertia (runner/sim/JointSpaceInertia.h): the once-per-step factorised M⁻¹ gives the
// responses Bullet's articulated-body pass gives (calcAccelerationDeltasMultiDof), to 1e-9, on a
// random floating-base tree with revolute, spherical and fixed joints, in random configurations.
#include <random>

#include <gtest/gtest.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include "runner/sim/JointSpaceInertia.h"
#include "tests/AllocationCounter.h"

namespace stairlab {
namespace {

struct RandomTree {
  explicit RandomTree(unsigned seed) : rng(seed) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_real_distribution<double> mass(0.05, 5.0);
    auto inertia = [&] { return btVector3(0.001 + 0.05 * (u(rng) + 1.0), 0.001 + 0.05 * (u(rng) + 1.0), 0.001 + 0.05 * (u(rng) + 1.0)); };
    auto vec = [&](double s) { return btVector3(s * u(rng), s * u(rng), s * u(rng)); };
    auto rotation = [&] { return btQuaternion(u(rng), u(rng), u(rng), 1.0 + u(rng) + 1e-3).normalized(); };
    constexpr int kLinks = 24;
    body = std::make_unique<btMultiBody>(kLinks, 6.0, btVector3(0.1, 0.2, 0.15), false, false);
    for (int i = 0; i < kLinks; ++i) {
      // Parents anywhere before the link: branches, chains and several children per link.
      const int parent = i == 0 ? -1 : std::uniform_int_distribution<int>(-1, i - 1)(rng);
      const int type = i % 5;  // 0, 2, 4 revolute, 1 spherical, 3 fixed
      if (type == 1) {
        body->setupSpherical(i, mass(rng), inertia(), parent, rotation(), vec(0.2), vec(0.1), true);
      } else if (type == 3) {
        body->setupFixed(i, mass(rng), inertia(), parent, rotation(), vec(0.2), vec(0.1), true);
      } else {
        body->setupRevolute(i, mass(rng), inertia(), parent, rotation(), vec(1.0).normalized(), vec(0.2), vec(0.1), true);
      }
    }
    body->finalizeMultiDof();
    body->setBaseWorldTransform(btTransform(rotation(), vec(2.0)));
    for (int i = 0; i < kLinks; ++i) {
      if (body->getLink(i).m_jointType == btMultibodyLink::eRevolute) body->setJointPos(i, 2.0 * u(rng));
      if (body->getLink(i).m_jointType == btMultibodyLink::eSpherical) {
        const btQuaternion q = rotation();
        const btScalar pos[4] = {q.x(), q.y(), q.z(), q.w()};
        body->setJointPosMultiDof(i, pos);
      }
    }
    // Bullet's caches as its constraint solve sees them: link world transforms, then the
    // articulated-body quantities its response pass reuses.
    body->forwardKinematics(scratch_q, scratch_local);
    body->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, scratch_r, scratch_v, scratch_m, false, false, false);
  }

  std::vector<double> bulletResponse(const std::vector<double>& force) {
    std::vector<double> out(force.size());
    body->calcAccelerationDeltasMultiDof(force.data(), out.data(), scratch_r, scratch_v);
    return out;
  }

  std::mt19937 rng;
  std::unique_ptr<btMultiBody> body;
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_local;
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
};

double maxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

TEST(JointSpaceInertia, UnitResponsesEqualBulletsPerRowResponses) {
  double worst = 0.0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    RandomTree tree(seed);
    JointSpaceInertia inertia(*tree.body);
    inertia.update(*tree.body);
    const int n = inertia.size();
    ASSERT_EQ(n, 6 + tree.body->getNumDofs());
    std::vector<double> ours(n);
    for (int k = 0; k < n; ++k) {
      std::vector<double> unit(n, 0.0);
      unit[k] = 1.0;
      const std::vector<double> bullet = tree.bulletResponse(unit);
      inertia.unitResponse(k, ours.data());
      const double scale = maxAbs(bullet);
      for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(ours[i] - bullet[i]) / scale);
    }
  }
  EXPECT_LT(worst, 1e-9);
}

// A contact-like dense force (a point force on a link and on the base) answers the same too.
TEST(JointSpaceInertia, DenseResponsesEqualBullets) {
  double worst = 0.0;
  for (unsigned seed = 21; seed <= 30; ++seed) {
    RandomTree tree(seed);
    JointSpaceInertia inertia(*tree.body);
    inertia.update(*tree.body);
    const int n = inertia.size();
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> force(n), ours(n);
    for (double& f : force) f = u(tree.rng);
    const std::vector<double> bullet = tree.bulletResponse(force);
    inertia.response(force.data(), ours.data());
    const double scale = maxAbs(bullet);
    for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(ours[i] - bullet[i]) / scale);
  }
  EXPECT_LT(worst, 1e-9);
}

// A contact Jacobian (a point force along a direction on one link: nonzero along the link's path
// to the root only) answers the same from the formed rows as from Bullet's pass.
TEST(JointSpaceInertia, ResponsesFromRowsEqualBulletsOnContactJacobians) {
  double worst = 0.0;
  for (unsigned seed = 41; seed <= 50; ++seed) {
    RandomTree tree(seed);
    JointSpaceInertia inertia(*tree.body);
    inertia.update(*tree.body);
    const int n = inertia.size();
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int link = -1; link < tree.body->getNumLinks(); ++link) {
      std::vector<double> jacobian(n), ours(n);
      const btVector3 point(u(tree.rng), u(tree.rng), u(tree.rng));
      const btVector3 normal = btVector3(u(tree.rng), u(tree.rng), u(tree.rng)).normalized();
      tree.body->fillContactJacobianMultiDof(link, point, normal, jacobian.data(), tree.scratch_r, tree.scratch_v,
                                             tree.scratch_m);
      const std::vector<double> bullet = tree.bulletResponse(jacobian);
      inertia.responseFromRows(jacobian.data(), ours.data());
      const double scale = maxAbs(bullet);
      for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(ours[i] - bullet[i]) / scale);
    }
  }
  EXPECT_LT(worst, 1e-9);
}

// The point Jacobian from the update's unit twists is Bullet's contact Jacobian, on every body
// (base included) of random trees, to round-off.
TEST(JointSpaceInertia, PointJacobianEqualsBulletsContactJacobian) {
  double worst = 0.0, largest = 0.0;
  for (unsigned seed = 51; seed <= 60; ++seed) {
    RandomTree tree(seed);
    JointSpaceInertia inertia(*tree.body);
    inertia.update(*tree.body);
    const int n = inertia.size();
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int link = -1; link < tree.body->getNumLinks(); ++link) {
      std::vector<double> bullet(n), ours(n);
      const btVector3 point(u(tree.rng), u(tree.rng), u(tree.rng));
      const btVector3 normal = btVector3(u(tree.rng), u(tree.rng), u(tree.rng)).normalized();
      tree.body->fillContactJacobianMultiDof(link, point, normal, bullet.data(), tree.scratch_r, tree.scratch_v,
                                             tree.scratch_m);
      const double p[3] = {point.x(), point.y(), point.z()}, d[3] = {normal.x(), normal.y(), normal.z()};
      inertia.pointJacobian(link + 1, p, d, ours.data());
      for (int i = 0; i < n; ++i) {
        worst = std::max(worst, std::abs(ours[i] - bullet[i]));
        largest = std::max(largest, std::abs(bullet[i]));
      }
    }
  }
  EXPECT_GT(largest, 0.5);
  EXPECT_LT(worst, 1e-12);
}

// The factor follows the configuration: after a move, update() gives the new responses, and
// nothing allocates once constructed.
TEST(JointSpaceInertia, UpdateFollowsTheConfigurationWithoutAllocating) {
  RandomTree tree(31);
  JointSpaceInertia inertia(*tree.body);
  inertia.update(*tree.body);
  const int n = inertia.size();
  std::vector<double> before(n), after(n);
  inertia.unitResponse(n - 1, before.data());
  tree.body->setJointPos(0, tree.body->getJointPos(0) + 0.7);
  tree.body->forwardKinematics(tree.scratch_q, tree.scratch_local);
  tree.body->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, tree.scratch_r, tree.scratch_v, tree.scratch_m, false, false,
                                                                   false);
  inertia.invalidate();
  EXPECT_FALSE(inertia.current());
  {
    testing::AllocationScope scope;
    inertia.update(*tree.body);
    inertia.unitResponse(n - 1, after.data());
    if (testing::AllocationScope::supported()) {
      EXPECT_EQ(scope.count(), 0);
    }
  }
  EXPECT_TRUE(inertia.current());
  std::vector<double> unit(n, 0.0);
  unit[n - 1] = 1.0;
  const std::vector<double> bullet = tree.bulletResponse(unit);
  double change = 0.0, error = 0.0;
  for (int i = 0; i < n; ++i) {
    change = std::max(change, std::abs(after[i] - before[i]));
    error = std::max(error, std::abs(after[i] - bullet[i]));
  }
  EXPECT_GT(change, 1e-6);
  EXPECT_LT(error, 1e-9 * maxAbs(bullet));
}

}  // namespace
}  // namespace stairlab
