#pragma once
// A 3D occupancy grid aligned with the course box (cells in the box frame).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "quadnav/course/course.hpp"

namespace quadnav {

/// Regular grid of cubic cells of edge `resolution` [m]. Cell (i, j, k) has its centre at
/// q = origin + (i + ½, j + ½, k + ½)·resolution in the grid frame; NED points are
/// p = frame_origin + R·q. A grid built by hand (tests) uses the identity frame.
class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  OccupancyGrid(const Eigen::Vector3i& dims, double resolution,
                const Eigen::Vector3d& origin = Eigen::Vector3d::Zero(),
                const Eigen::Vector3d& frame_origin = Eigen::Vector3d::Zero(),
                const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity());

  const Eigen::Vector3i& dims() const { return dims_; }
  double resolution() const { return resolution_; }
  int size() const { return dims_.prod(); }
  int index(int i, int j, int k) const { return (k * dims_[1] + j) * dims_[0] + i; }
  Eigen::Vector3i cell(int idx) const {
    return {idx % dims_[0], (idx / dims_[0]) % dims_[1], idx / (dims_[0] * dims_[1])};
  }
  bool inside(const Eigen::Vector3i& c) const {
    return (c.array() >= 0).all() && (c.array() < dims_.array()).all();
  }
  bool occupied(int idx) const { return occ_[idx] != 0; }
  void setOccupied(int idx, bool v) { occ_[idx] = v ? 1 : 0; }
  int occupiedCount() const;

  /// Centre of a cell in NED.
  Eigen::Vector3d center(int idx) const;
  /// The cell containing a NED point, if within the grid.
  std::optional<int> cellOf(const Eigen::Vector3d& p) const;
  /// Whether the straight segment a→b (NED) crosses only free cells (sampled at ¼ cell).
  bool lineOfSight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

 private:
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  double resolution_ = 0.1;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d frame_origin_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
  std::vector<std::uint8_t> occ_;
};

/// How the planner's grid is built from a course.
struct GridOptions {
  double resolution = 0.1;  ///< cell edge [m]
  /// Clearance every free cell centre keeps from obstacles and walls [m]; negative: use the
  /// course's ρ + vehicle radius.
  double clearance = -1.0;
  std::int64_t max_cells = 50'000'000;  ///< refuse larger grids (memory bound)
};

/// Occupancy of the course's box: a cell is occupied when its centre is closer than the
/// clearance to a wall or to an obstacle. Cells within the clearance of the start or the target
/// that are outside every true obstacle (grown by the vehicle radius) stay free, so a start
/// close to an obstacle can still leave it. Throws std::length_error past max_cells.
OccupancyGrid buildOccupancyGrid(const Course& course, const GridOptions& opt);

}  // namespace quadnav
