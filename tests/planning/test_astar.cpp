#include <gtest/gtest.h>

#include <cmath>

#include "quadnav/planning/astar.hpp"

namespace quadnav {
namespace {

// A canned 20×12×6 grid with a wall at i = 10 that has a single hole.
OccupancyGrid wallWithHole() {
  OccupancyGrid g({20, 12, 6}, 0.1);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 12; ++j)
      if (!(j == 9 && k == 4)) g.setOccupied(g.index(10, j, k), true);
  return g;
}

void expectValidPath(const OccupancyGrid& g, const GridPath& p, int start, int goal) {
  ASSERT_TRUE(p.solved());
  ASSERT_FALSE(p.cells.empty());
  EXPECT_EQ(p.cells.front(), start);
  EXPECT_EQ(p.cells.back(), goal);
  for (std::size_t i = 0; i < p.cells.size(); ++i) {
    EXPECT_FALSE(g.occupied(p.cells[i])) << "cell " << i << " occupied";
    if (i > 0) {
      const Eigen::Vector3i d = g.cell(p.cells[i]) - g.cell(p.cells[i - 1]);
      EXPECT_LE(d.cwiseAbs().maxCoeff(), 1) << "jump at " << i;
      EXPECT_GT(d.cwiseAbs().maxCoeff(), 0);
    }
  }
  const double straight = (g.center(goal) - g.center(start)).norm();
  EXPECT_GE(p.cost + 1e-9, straight);
}

TEST(AStar, ADeadlineThatHasPassedEndsInTimeout) {
  OccupancyGrid g({200, 120, 60}, 0.05);  // open space: the search expands many cells
  const int s = g.index(1, 1, 1), t = g.index(198, 118, 58);
  const GridPath p = AStarPlanner(g).solve(s, t, 1e-9);
  EXPECT_EQ(p.status, PlanStatus::kTimeout);
  EXPECT_FALSE(p.solved());
  EXPECT_TRUE(p.cells.empty());
  EXPECT_TRUE(AStarPlanner(g).solve(s, t, 0.0).solved());  // no deadline
}

TEST(AStar, FindsThePathThroughTheHole) {
  const OccupancyGrid g = wallWithHole();
  const int s = g.index(1, 1, 1), t = g.index(18, 2, 1);
  const GridPath p = AStarPlanner(g).solve(s, t);
  expectValidPath(g, p, s, t);
  bool through = false;
  for (int c : p.cells) through = through || g.cell(c) == Eigen::Vector3i(10, 9, 4);
  EXPECT_TRUE(through);
}

TEST(AStar, OpenGridGivesTheOctileDistance) {
  OccupancyGrid g({30, 30, 30}, 0.1);
  const int s = g.index(0, 0, 0), t = g.index(20, 10, 5);
  const GridPath p = AStarPlanner(g).solve(s, t);
  expectValidPath(g, p, s, t);
  const double expected = 0.1 * (5 * std::sqrt(3.0) + 5 * std::sqrt(2.0) + 10);
  EXPECT_NEAR(p.cost, expected, 1e-6);
}

TEST(AStar, BlockedMapEndsInNoPath) {
  OccupancyGrid g = wallWithHole();
  g.setOccupied(g.index(10, 9, 4), true);
  const GridPath p = AStarPlanner(g).solve(g.index(1, 1, 1), g.index(18, 2, 1));
  EXPECT_EQ(p.status, PlanStatus::kNoPath);
  EXPECT_TRUE(p.cells.empty());
  EXPECT_GT(p.expanded, 0);
}

TEST(AStar, StartEqualsGoal) {
  const OccupancyGrid g = wallWithHole();
  const int s = g.index(3, 3, 3);
  const GridPath p = AStarPlanner(g).solve(s, s);
  ASSERT_TRUE(p.solved());
  EXPECT_EQ(p.cells, std::vector<int>{s});
  EXPECT_DOUBLE_EQ(p.cost, 0.0);
}

TEST(AStar, OccupiedOrOutsideEndpointsAreReported) {
  const OccupancyGrid g = wallWithHole();
  EXPECT_EQ(AStarPlanner(g).solve(g.index(10, 0, 0), 0).status, PlanStatus::kInvalidStart);
  EXPECT_EQ(AStarPlanner(g).solve(0, g.index(10, 0, 0)).status, PlanStatus::kInvalidGoal);
  EXPECT_EQ(AStarPlanner(g).solve(-1, 0).status, PlanStatus::kInvalidStart);
  EXPECT_EQ(AStarPlanner(g).solve(0, g.size()).status, PlanStatus::kInvalidGoal);
}

TEST(AStar, DoesNotCutOccupiedCorners) {
  // Two occupied cells touching diagonally: the diagonal between them is closed.
  OccupancyGrid g({3, 3, 1}, 1.0);
  g.setOccupied(g.index(1, 0, 0), true);
  g.setOccupied(g.index(0, 1, 0), true);
  EXPECT_EQ(AStarPlanner(g).solve(g.index(0, 0, 0), g.index(2, 2, 0)).status, PlanStatus::kNoPath);
}

}  // namespace
}  // namespace quadnav
