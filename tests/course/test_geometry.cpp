#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "quadnav/course/course.hpp"
#include "quadnav/course/generator.hpp"

namespace quadnav {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(OrientedBox, AxisAlignedDistances) {
  const OrientedBox b({5, 3, -2}, {10, 6, 4}, {0, 0, 0});
  EXPECT_DOUBLE_EQ(b.signedDistance({5, 3, -2}), 2.0);
  EXPECT_DOUBLE_EQ(b.signedDistance({0.5, 3, -2}), 0.5);
  EXPECT_DOUBLE_EQ(b.signedDistance({0.0, 3, -2}), 0.0);  // on a face
  EXPECT_DOUBLE_EQ(b.signedDistance({-0.3, 3, -2}), -0.3);
  EXPECT_TRUE(b.contains({0.0, 0.0, 0.0}));  // a corner
  EXPECT_EQ(b.nearestFace({0.2, 3, -2}), 0);
  EXPECT_EQ(b.nearestFace({5, 3, -0.1}), 5);
  EXPECT_DOUBLE_EQ(b.minZ(), -4.0);
  EXPECT_DOUBLE_EQ(b.maxZ(), 0.0);
}

TEST(OrientedBox, RotatedBoxUsesItsOwnAxes) {
  // Yawed 90°: the box's x axis points east.
  const OrientedBox b({0, 0, 0}, {4, 2, 2}, {0, 0, kPi / 2});
  EXPECT_TRUE(b.contains({0.0, 1.9, 0.0}));
  EXPECT_FALSE(b.contains({1.9, 0.0, 0.0}));
  EXPECT_NEAR(b.signedDistance({0.0, 1.5, 0.0}), 0.5, 1e-12);
  // Tilted 45° in pitch: a point straight above the centre at 1.2 m is outside a 2-m-tall box
  // only when the tilt is taken into account.
  const OrientedBox t({0, 0, 0}, {2, 2, 2}, {0, kPi / 4, 0});
  EXPECT_TRUE(t.contains({0.0, 0.0, -1.2}));
  EXPECT_NEAR(t.signedDistance({0.0, 0.0, -1.2}), 1.0 - 1.2 / std::sqrt(2.0), 1e-12);
  double top, bottom;
  ASSERT_TRUE(t.verticalExtent(0.0, 0.0, top, bottom));
  EXPECT_NEAR(top, -std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(bottom, std::sqrt(2.0), 1e-12);
  EXPECT_FALSE(t.verticalExtent(3.0, 0.0, top, bottom));
}

TEST(Ellipse, SignedDistanceIsExact) {
  EXPECT_NEAR(ellipseSignedDistance(2, 1, 3, 0), 1.0, 1e-12);
  EXPECT_NEAR(ellipseSignedDistance(2, 1, 0, 3), 2.0, 1e-12);
  EXPECT_NEAR(ellipseSignedDistance(2, 1, 0, 0), -1.0, 1e-12);
  EXPECT_NEAR(ellipseSignedDistance(1, 1, 2, 2), std::sqrt(8.0) - 1.0, 1e-12);  // circle
  EXPECT_NEAR(ellipseSignedDistance(2, 1, 2, 0), 0.0, 1e-12);                   // on it
  // A boundary point pushed out along its normal by δ is at distance δ.
  const double t = 0.7, a = 3, b = 1.2, d = 0.25;
  const Eigen::Vector2d p(a * std::cos(t), b * std::sin(t));
  const Eigen::Vector2d n = Eigen::Vector2d(p[0] / (a * a), p[1] / (b * b)).normalized();
  const Eigen::Vector2d q = p + d * n, r = p - 0.1 * n;
  EXPECT_NEAR(ellipseSignedDistance(a, b, q[0], q[1]), d, 1e-10);
  EXPECT_NEAR(ellipseSignedDistance(a, b, r[0], r[1]), -0.1, 1e-10);
  EXPECT_NEAR(ellipseSignedDistance(b, a, q[1], q[0]), d, 1e-10);  // axes swapped
}

TEST(EllipticCylinder, TopAndRotation) {
  EllipticCylinder o;
  o.center = {1, 2};
  o.semi_axes = {2, 0.5};
  o.top_z = -1.0;
  o.yaw_rad = kPi / 2;  // long axis now points east (y)
  EXPECT_TRUE(o.occupies({1.0, 3.5, 0.0}));
  EXPECT_FALSE(o.occupies({2.5, 2.0, 0.0}));
  EXPECT_FALSE(o.occupies({1.0, 2.0, -1.0}));  // exactly at the top: free
  EXPECT_TRUE(o.occupies({1.0, 2.0, -0.999}));
  EXPECT_NEAR(o.signedDistance({1.0, 2.0, -1.5}), 0.5, 1e-12);   // above the top
  EXPECT_NEAR(o.signedDistance({1.0, 2.0, -0.8}), -0.2, 1e-12);  // under the top: depth 0.2
  EXPECT_NEAR(o.signedDistance({1.0, 2.0, -1.0}), 0.0, 1e-12);
  EXPECT_NEAR(o.signedDistance({1.0, 4.5, 0.0}), 0.5, 1e-12);  // beyond the long end
  EXPECT_NEAR(o.signedDistance({1.0, 4.5, -1.3}), std::hypot(0.5, 0.3), 1e-12);  // above an edge
  EXPECT_NEAR(o.signedDistance({1.3, 2.0, 0.0}), -0.2, 1e-12);  // inside near a side
  const EllipticCylinder g = o.inflated(0.1);
  EXPECT_DOUBLE_EQ(g.semi_axes[0], 2.1);
  EXPECT_DOUBLE_EQ(g.top_z, -1.1);
  EXPECT_TRUE(g.occupies({1.0, 4.05, -1.05}));
}

TEST(EllipticCylinder, GapBetweenEllipses) {
  EllipticCylinder a, b;
  a.center = {0, 0};
  a.semi_axes = {1, 1};
  b.center = {3, 0};
  b.semi_axes = {0.5, 2};
  EXPECT_NEAR(ellipseGap(a, b), 1.5, 1e-9);
  b.center = {1.2, 0};
  EXPECT_DOUBLE_EQ(ellipseGap(a, b), 0.0);  // overlapping
  b.center = {0.1, 0};
  b.semi_axes = {0.2, 0.2};
  EXPECT_DOUBLE_EQ(ellipseGap(a, b), 0.0);  // contained
  // Rotated ellipses: the long axis of b turned toward a shortens the gap.
  b.center = {4, 0};
  b.semi_axes = {0.5, 2};
  b.yaw_rad = kPi / 2;
  EXPECT_NEAR(ellipseGap(a, b), 1.0, 1e-9);
}

// computeMinGap skips the pairs whose bound (centre distance less both circumscribed radii)
// cannot beat the smallest gap found: it must still equal the minimum over every pair.
TEST(EllipticCylinder, MinGapEqualsTheMinimumOverEveryPair) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    GeneratorOptions g;
    g.obstacles = 2 + static_cast<int>(seed % 9);
    const Course c = generateCourse(seed, g);
    double brute = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < c.obstacles.size(); ++i)
      for (std::size_t j = i + 1; j < c.obstacles.size(); ++j)
        brute = std::min(brute, ellipseGap(c.obstacles[i], c.obstacles[j]));
    ASSERT_TRUE(computeMinGap(c.obstacles).has_value()) << "seed " << seed;
    EXPECT_EQ(*computeMinGap(c.obstacles), brute) << "seed " << seed;
  }
}

}  // namespace
}  // namespace quadnav
