#pragma once
// From a grid path to the planned polyline: line-of-sight shortcutting, arc-length resampling,
// and the whole planning pipeline on a course.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "quadnav/planning/astar.hpp"

namespace quadnav {

using Polyline = std::vector<Eigen::Vector3d>;

/// Length of a polyline [m].
double polylineLength(const Polyline& path);

/// Greedy line-of-sight shortcut: keeps a vertex only where the segment from the last kept
/// vertex to the next one would cross an occupied cell or, with a course, come nearer than the
/// vehicle's radius to its true geometry (a coarse grid's cell centres can miss a thin
/// obstacle). Endpoints are kept.
Polyline shortcut(const OccupancyGrid& grid, const Polyline& path, const Course* course = nullptr);

/// Where the polyline, sampled every `step` metres, first takes the vehicle (its radius) out of
/// the box or into an obstacle of the true geometry: "obstacles[12] at (1.40, 3.00, -1.05)", or
/// "" when it does not.
std::string polylineCollision(const Course& course, const Polyline& path, double step = 0.02);

/// N + 1 points equally spaced by arc length along the polyline (first and last kept);
/// a path of zero length gives N + 1 copies of its point.
Polyline resampleByArcLength(const Polyline& path, int N);

struct PlannerOptions {
  GridOptions grid;
  double deadline_s = 5.0;  ///< A* gives up after this long
};

/// Result of planning a course: status, the shortcut polyline from start to target, figures.
struct PlanResult {
  PlanStatus status = PlanStatus::kNoPath;
  std::string message;  ///< a sentence for people when not solved
  Polyline path;        ///< start position first, target last (after shortcutting)
  /// polylineCollision of `path`: "" when collision free; else the grid was too coarse for the
  /// course (its cell centres missed an obstacle), and `path` is no plan to fly.
  std::string collision;
  double length = 0.0;       ///< of `path` [m]
  double grid_length = 0.0;  ///< of the raw A* cell path [m]
  int expanded = 0;
  int grid_cells = 0;
  int occupied_cells = 0;
  double grid_time_s = 0.0;
  double search_time_s = 0.0;
  bool solved() const { return status == PlanStatus::kSolved; }
};

/// For a plan with a `collision`: "path at resolution R m crosses <collision>: the grid is too
/// coarse for this course" (the callers' sentences begin with it).
std::string coarseGridMessage(const PlanResult& plan, double resolution);

/// Builds the grid, runs A* between the cells of start and target, and shortcuts the path.
PlanResult planCourse(const Course& course, const PlannerOptions& opt);

}  // namespace quadnav
