#include <gtest/gtest.h>

#include "quadnav/course/trajectory_check.hpp"

namespace quadnav {
namespace {

Course simpleCourse() {
  Course c;
  c.box = OrientedBox({5, 3, -2}, {10, 6, 4}, {0, 0, 0});
  EllipticCylinder o;
  o.center = {5, 3};
  o.semi_axes = {1, 1};
  o.top_z = -2.0;
  c.obstacles.push_back(o);
  return c;
}

TEST(TrajectoryCheck, StraightLineThroughAnObstacleIsCaughtWithItsDepth) {
  const Course c = simpleCourse();
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i <= 100; ++i) {
    t.push_back(0.1 * i);
    p.push_back({0.5 + 0.09 * i, 3.0, -1.0});
  }
  const ClearanceReport r = checkTrajectory(c, t, p, 0.0);
  ASSERT_FALSE(r.collisionFree());
  EXPECT_EQ(r.first_violation->what, "obstacles[0]");
  EXPECT_NEAR(r.first_violation->t, 4.0, 0.11);      // enters at x = 4
  EXPECT_NEAR(r.first_violation->depth, 1.0, 0.05);  // below the top by 1 m at the centre
  EXPECT_LT(r.min_clearance, 0.0);
}

TEST(TrajectoryCheck, FlyingOverCountsTheRadius) {
  const Course c = simpleCourse();
  std::vector<double> t{0, 1, 2};
  std::vector<Eigen::Vector3d> p{{3, 3, -2.3}, {5, 3, -2.3}, {7, 3, -2.3}};
  EXPECT_TRUE(checkTrajectory(c, t, p, 0.0).collisionFree());
  EXPECT_NEAR(checkTrajectory(c, t, p, 0.0).min_obstacle_clearance, 0.3, 1e-12);
  const ClearanceReport r = checkTrajectory(c, t, p, 0.4);
  ASSERT_FALSE(r.collisionFree());
  EXPECT_NEAR(r.first_violation->depth, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(r.first_violation->t, 1.0);
}

TEST(TrajectoryCheck, LeavingTheBoxNamesTheFace) {
  const Course c = simpleCourse();
  std::vector<double> t{0, 1};
  std::vector<Eigen::Vector3d> p{{1, 1, -1}, {1, 1, 0.2}};
  const ClearanceReport r = checkTrajectory(c, t, p, 0.0);
  ASSERT_FALSE(r.collisionFree());
  EXPECT_EQ(r.first_violation->what, "box face +z");
  EXPECT_NEAR(r.first_violation->depth, 0.2, 1e-12);
  EXPECT_EQ(r.violating_samples, 1);
}

}  // namespace
}  // namespace quadnav
