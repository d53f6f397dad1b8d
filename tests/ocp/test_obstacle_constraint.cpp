#include <gtest/gtest.h>

#include <cmath>

#include "quadnav/numdiff/finite_differences.hpp"
#include "quadnav/ocp/obstacle_constraint.hpp"

namespace quadnav {
namespace {

EllipticCylinder rotatedEllipse() {
  EllipticCylinder o;
  o.center = {1.0, -0.5};
  o.semi_axes = {0.9, 0.4};
  o.yaw_rad = 0.6;
  o.top_z = -1.5;
  return o;
}

struct Case {
  bool flyable;
  Eigen::Vector3d p;
};

class ObstacleDerivatives : public ::testing::TestWithParam<Case> {};

TEST_P(ObstacleDerivatives, MatchFiniteDifferences) {
  const ObstacleConstraint c(rotatedEllipse(), GetParam().flyable, 20.0, 0.02);
  const Eigen::Vector3d p = GetParam().p;
  const ObstacleEvaluation e = c.evaluate(p);
  EXPECT_NEAR(e.value, c.value(p), 1e-14);
  auto f = [&](const Eigen::VectorXd& q) { return c.value(q); };
  const Eigen::MatrixXd g = numdiff::jacobian(
      [&](const Eigen::VectorXd& q) { return Eigen::VectorXd::Constant(1, f(q)); }, p);
  EXPECT_LT((e.gradient.transpose() - g).cwiseAbs().maxCoeff(), 1e-7);
  const Eigen::MatrixXd H = numdiff::hessian(f, p, 1e-4);
  EXPECT_LT((e.hessian - H).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + H.cwiseAbs().maxCoeff()));
}

INSTANTIATE_TEST_SUITE_P(
    Points, ObstacleDerivatives,
    ::testing::Values(Case{true, {1.2, -0.3, -1.0}},   // inside, below the top
                      Case{true, {1.1, -0.4, -1.52}},  // inside, just above the top (switching)
                      Case{true, {2.3, 0.4, -1.4}},    // outside, near the top
                      Case{true, {0.2, -1.3, -0.5}},   // outside, low
                      Case{false, {1.2, -0.3, -1.0}},  // ellipse only
                      Case{false, {2.3, 0.4, -1.4}}));

TEST(ObstacleConstraint, FeasibleSetImpliesTheDisjunction) {
  // Wherever c ≥ lower bound, the point is outside the ellipse or above the top.
  const EllipticCylinder o = rotatedEllipse();
  const ObstacleConstraint c(o, true, 20.0, 0.0);
  EXPECT_NEAR(c.lowerBound(), std::log(2.0) / 20.0, 1e-15);
  int feasible = 0;
  for (double x = -0.5; x <= 2.5; x += 0.05)
    for (double y = -2.0; y <= 1.0; y += 0.05)
      for (double z = -2.2; z <= -0.8; z += 0.05) {
        const Eigen::Vector3d p(x, y, z);
        if (c.value(p) >= c.lowerBound()) {
          ++feasible;
          EXPECT_FALSE(o.occupies(p)) << p.transpose();
        }
      }
  EXPECT_GT(feasible, 1000);
  // And the ellipse-only form with a margin keeps away from the ellipse.
  const ObstacleConstraint tall(o, false, 20.0, 0.02);
  EXPECT_LT(tall.value(Eigen::Vector3d(1.0, -0.5, -3.0)), tall.lowerBound());  // above: still out
}

}  // namespace
}  // namespace quadnav
