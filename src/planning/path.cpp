#include "quadnav/planning/path.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "quadnav/course/trajectory_check.hpp"

namespace quadnav {

double polylineLength(const Polyline& path) {
  double L = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) L += (path[i] - path[i - 1]).norm();
  return L;
}

std::string polylineCollision(const Course& course, const Polyline& path, double step) {
  Polyline dense;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil((path[i + 1] - path[i]).norm() / step)));
    for (int s = 0; s < n; ++s) dense.push_back(path[i] + (path[i + 1] - path[i]) * (1.0 * s / n));
  }
  if (!path.empty()) dense.push_back(path.back());
  std::vector<double> index(dense.size());  // the "times" of the check: sample numbers
  std::iota(index.begin(), index.end(), 0.0);
  const ClearanceReport r = checkTrajectory(course, index, dense, course.vehicle.limits.radius);
  if (r.collisionFree()) return "";
  const Eigen::Vector3d& p = dense[static_cast<std::size_t>(r.first_violation->t)];
  char where[96];
  std::snprintf(where, sizeof where, " at (%.2f, %.2f, %.2f)", p[0], p[1], p[2]);
  return r.first_violation->what + where;
}

std::string coarseGridMessage(const PlanResult& plan, double resolution) {
  char r[32];
  std::snprintf(r, sizeof r, "%g", resolution);
  return std::string("path at resolution ") + r + " m crosses " + plan.collision +
         ": the grid is too coarse for this course";
}

Polyline shortcut(const OccupancyGrid& grid, const Polyline& path, const Course* course) {
  if (path.size() <= 2) return path;
  Polyline out{path.front()};
  std::size_t anchor = 0;
  while (anchor + 1 < path.size()) {
    // The farthest vertex visible from the anchor (the next one always is: adjacent cells).
    std::size_t next = anchor + 1;
    for (std::size_t j = path.size() - 1; j > anchor + 1; --j) {
      if (grid.lineOfSight(path[anchor], path[j]) &&
          (!course || polylineCollision(*course, {path[anchor], path[j]}).empty())) {
        next = j;
        break;
      }
    }
    out.push_back(path[next]);
    anchor = next;
  }
  return out;
}

Polyline resampleByArcLength(const Polyline& path, int N) {
  Polyline out;
  out.reserve(N + 1);
  if (path.empty()) return out;
  std::vector<double> s(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i) s[i] = s[i - 1] + (path[i] - path[i - 1]).norm();
  const double L = s.back();
  std::size_t seg = 0;
  for (int k = 0; k <= N; ++k) {
    if (k == N || L == 0.0) {
      out.push_back(k == N ? path.back() : path.front());
      continue;
    }
    const double target = L * k / N;
    while (seg + 2 < path.size() && s[seg + 1] < target) ++seg;
    const double len = s[seg + 1] - s[seg];
    const double a = len > 0.0 ? (target - s[seg]) / len : 0.0;
    out.push_back(path[seg] + a * (path[seg + 1] - path[seg]));
  }
  return out;
}

PlanResult planCourse(const Course& course, const PlannerOptions& opt) {
  using Clock = std::chrono::steady_clock;
  PlanResult res;
  const auto t0 = Clock::now();
  const OccupancyGrid grid = buildOccupancyGrid(course, opt.grid);
  const auto t1 = Clock::now();
  res.grid_time_s = std::chrono::duration<double>(t1 - t0).count();
  res.grid_cells = grid.size();
  res.occupied_cells = grid.occupiedCount();
  const auto sc = grid.cellOf(course.start.position);
  const auto gc = grid.cellOf(course.target.position);
  GridPath gp = AStarPlanner(grid).solve(sc.value_or(-1), gc.value_or(-1), opt.deadline_s);
  res.search_time_s = std::chrono::duration<double>(Clock::now() - t1).count();
  res.status = gp.status;
  res.expanded = gp.expanded;
  switch (gp.status) {
    case PlanStatus::kSolved:
      break;
    case PlanStatus::kNoPath:
      res.message = "no collision-free path from start to target at resolution " +
                    std::to_string(opt.grid.resolution) + " m (" + std::to_string(gp.expanded) +
                    " cells explored)";
      return res;
    case PlanStatus::kInvalidStart:
      res.message = "the start has no free grid cell (too close to a wall or an obstacle)";
      return res;
    case PlanStatus::kInvalidGoal:
      res.message = "the target has no free grid cell (too close to a wall or an obstacle)";
      return res;
    case PlanStatus::kTimeout:
      res.message = "A* stopped at its deadline of " + std::to_string(opt.deadline_s) + " s";
      return res;
  }
  // Cell centres, with the exact start and target at the ends.
  Polyline raw;
  raw.reserve(gp.cells.size() + 2);
  raw.push_back(course.start.position);
  for (int c : gp.cells) raw.push_back(grid.center(c));
  raw.push_back(course.target.position);
  res.grid_length = polylineLength(raw);
  res.path = shortcut(grid, raw, &course);
  res.length = polylineLength(res.path);
  res.collision = polylineCollision(course, res.path);
  return res;
}

}  // namespace quadnav
