#pragma once
// 3D A* over an OccupancyGrid with 26-connectivity (no cutting of occupied corners).
#include <string_view>
#include <vector>

#include "quadnav/planning/occupancy_grid.hpp"

namespace quadnav {

enum class PlanStatus {
  kSolved,        ///< a path was found
  kNoPath,        ///< the free space connecting start and goal does not exist
  kInvalidStart,  ///< start outside the grid or in an occupied cell
  kInvalidGoal,   ///< goal outside the grid or in an occupied cell
  kTimeout,       ///< the deadline passed before the search ended
};
std::string_view toString(PlanStatus s);

/// A grid path: cell indices from start to goal.
struct GridPath {
  PlanStatus status = PlanStatus::kNoPath;
  std::vector<int> cells;
  double cost = 0.0;  ///< length of the cell-centre polyline [m]
  int expanded = 0;   ///< cells taken off the open list
  bool solved() const { return status == PlanStatus::kSolved; }
};

/// A* with the admissible and consistent octile heuristic of 26-connected grids
/// (√3·d₃ + √2·(d₂ − d₃) + (d₁ − d₂) for the sorted per-axis distances d₁ ≥ d₂ ≥ d₃).
/// Diagonal moves are allowed only where every face-adjacent cell they pass is free.
class AStarPlanner {
 public:
  explicit AStarPlanner(const OccupancyGrid& grid) : grid_(grid) {}
  /// Searches from cell `start` to cell `goal`; gives up after `deadline_s` seconds (≤ 0: none).
  GridPath solve(int start, int goal, double deadline_s = 0.0) const;

 private:
  const OccupancyGrid& grid_;
};

}  // namespace quadnav
