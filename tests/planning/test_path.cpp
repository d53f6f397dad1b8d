#include <gtest/gtest.h>

#include <cmath>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/course/trajectory_check.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "quadnav/planning/path.hpp"

namespace quadnav {
namespace {

std::string coursePath(const std::string& name) {
  return std::string(QUADNAV_SOURCE_DIR) + "/courses/" + name + ".json";
}

TEST(Resample, SpacingIsEqualByArcLength) {
  const Polyline path{{0, 0, 0}, {1, 0, 0}, {1, 2, 0}, {1, 2, 0}, {4, 2, 4}};
  const int N = 37;
  const Polyline r = resampleByArcLength(path, N);
  ASSERT_EQ(r.size(), static_cast<std::size_t>(N + 1));
  EXPECT_EQ(r.front(), path.front());
  EXPECT_EQ(r.back(), path.back());
  // Arc-length position of every sample along the original polyline.
  auto arc = [&](const Eigen::Vector3d& q) {
    double s = 0.0, best = 1e9, at = 0.0;
    for (std::size_t i = 1; i < path.size(); ++i) {
      const Eigen::Vector3d d = path[i] - path[i - 1];
      const double len = d.norm();
      if (len > 0) {
        const double a = std::clamp((q - path[i - 1]).dot(d) / (len * len), 0.0, 1.0);
        const double dist = (path[i - 1] + a * d - q).norm();
        if (dist < best) best = dist, at = s + a * len;
      }
      s += len;
    }
    return at;
  };
  const double L = polylineLength(path);
  for (int k = 0; k <= N; ++k) EXPECT_NEAR(arc(r[k]), L * k / N, 1e-9) << k;
}

TEST(Resample, ZeroLengthPath) {
  const Polyline r = resampleByArcLength({{1, 2, 3}}, 4);
  ASSERT_EQ(r.size(), 5u);
  for (const auto& p : r) EXPECT_EQ(p, Eigen::Vector3d(1, 2, 3));
}

TEST(Shortcut, OpenSpaceBecomesOneSegment) {
  OccupancyGrid g({10, 10, 10}, 0.1);
  Polyline zigzag;
  for (int i = 0; i < 10; ++i) zigzag.push_back(g.center(g.index(i, i % 2, 5)));
  const Polyline s = shortcut(g, zigzag);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.front(), zigzag.front());
  EXPECT_EQ(s.back(), zigzag.back());
}

TEST(InitialGuess, ReachAndHoldSitsOnTheTargetAfterTheReachNode) {
  const Polyline path{{0, 0, -1}, {3, 0, -1}, {3, 4, -1}};
  const Trajectory tr = guessReachAndHold(path, 20, 12, 0.1, 0.47);
  ASSERT_EQ(tr.x.size(), 21u);
  ASSERT_EQ(tr.u.size(), 20u);
  for (int k = 12; k <= 20; ++k) EXPECT_EQ(tr.x[k].head<3>(), path.back());
  EXPECT_NEAR((tr.x[6].head<3>() - Eigen::Vector3d(3, 0.5, -1)).norm(), 0.0, 1e-12);  // 3.5 m of 7
  for (const auto& x : tr.x) EXPECT_TRUE(x.tail<9>().isZero(0.0));
  for (const auto& u : tr.u) EXPECT_EQ(u, Input::Constant(0.47));
  const Trajectory eq4 = guessAlongPath(path, 20, 0.1, 0.47);
  EXPECT_NEAR((eq4.x[10].head<3>() - Eigen::Vector3d(3, 0.5, -1)).norm(), 0.0, 1e-12);
}

// Every bundled course: A* finds a path whose dense samples keep the inflated clearance
// (less half a cell for the grid's discretisation) and that is never shorter than the line.
class BundledCourse : public ::testing::TestWithParam<const char*> {};

TEST_P(BundledCourse, PlannerFindsACollisionFreePath) {
  const Course c = loadCourse(coursePath(GetParam()));
  PlannerOptions opt;
  const PlanResult r = planCourse(c, opt);
  ASSERT_TRUE(r.solved()) << r.message;
  EXPECT_EQ(r.path.front(), c.start.position);
  EXPECT_EQ(r.path.back(), c.target.position);
  EXPECT_GE(r.length + 1e-9, (c.target.position - c.start.position).norm());
  EXPECT_LE(r.length, r.grid_length + 1e-9);
  const Polyline dense = resampleByArcLength(r.path, 2000);
  std::vector<double> t(dense.size(), 0.0);
  const ClearanceReport rep = checkTrajectory(c, t, dense, c.vehicle.limits.radius);
  EXPECT_TRUE(rep.collisionFree())
      << rep.first_violation->what << " depth " << rep.first_violation->depth;
  // The inflated clearance: ρ beyond the vehicle's radius, less half a cell diagonal.
  if (!c.obstacles.empty()) {
    EXPECT_GE(rep.min_obstacle_clearance,
              c.inflation() - 0.5 * std::sqrt(3.0) * opt.grid.resolution);
  }
}

INSTANTIATE_TEST_SUITE_P(Courses, BundledCourse,
                         ::testing::Values("default", "rotated", "flyover", "narrow10", "maze"));

// At 0.5 m the grid's cell centres miss most of the forest's pillars (0.12 m, 0.22 m with the
// clearance); the grid path winds between the cells it did mark, and the shortcut took it
// straight through the pillar at (1.4, 3.0). With the course, the shortcut keeps the true
// geometry: the path is collision free.
TEST(PlanCourse, ACoarseGridsShortcutDoesNotCrossAnObstacle) {
  const Course c = loadCourse(coursePath("forest"));
  PlannerOptions opt;
  opt.grid.resolution = 0.5;
  const PlanResult r = planCourse(c, opt);
  ASSERT_TRUE(r.solved()) << r.message;
  EXPECT_EQ(r.collision, "");
  const Polyline dense = resampleByArcLength(r.path, 4000);
  const std::vector<double> t(dense.size(), 0.0);
  EXPECT_TRUE(checkTrajectory(c, t, dense, c.vehicle.limits.radius).collisionFree());
  OccupancyGrid grid = buildOccupancyGrid(c, opt.grid);
  const Polyline line{c.start.position, c.target.position};
  EXPECT_TRUE(grid.lineOfSight(line[0], line[1]));  // what the grid alone would allow
  EXPECT_NE(polylineCollision(c, line).find("obstacles["), std::string::npos);
}

// A wall thinner than the cells (6 cm, 4 m wide, full height, on a cell boundary): the 0.5 m
// grid misses it, every grid path crosses it, and the plan says where.
TEST(PlanCourse, APathThroughAnObstacleTheGridMissedIsReported) {
  Course c = loadCourse(coursePath("default"));
  c.obstacles.clear();
  EllipticCylinder wall;
  wall.center = {5.0, 3.0};
  wall.semi_axes = {0.03, 2.0};
  wall.top_z = -10.0;
  c.obstacles.push_back(wall);
  PlannerOptions opt;
  opt.grid.resolution = 0.5;
  const PlanResult r = planCourse(c, opt);
  ASSERT_TRUE(r.solved()) << r.message;
  EXPECT_EQ(r.collision.rfind("obstacles[0] at (", 0), 0u) << r.collision;
  opt.grid.resolution = 0.1;
  const PlanResult fine = planCourse(c, opt);
  ASSERT_TRUE(fine.solved()) << fine.message;
  EXPECT_EQ(fine.collision, "");
}

TEST(PlanCourse, BlockedCourseHasNoPath) {
  Course c = loadCourse(coursePath("default"));
  // A wall of one tall obstacle across the whole box.
  EllipticCylinder wall;
  wall.center = {5.0, 3.0};
  wall.semi_axes = {0.3, 10.0};
  wall.top_z = -10.0;
  c.obstacles.push_back(wall);
  const PlanResult r = planCourse(c, PlannerOptions{});
  EXPECT_EQ(r.status, PlanStatus::kNoPath);
  EXPECT_FALSE(r.message.empty());
}

}  // namespace
}  // namespace quadnav
