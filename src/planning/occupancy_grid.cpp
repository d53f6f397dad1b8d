#include "quadnav/planning/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace quadnav {

OccupancyGrid::OccupancyGrid(const Eigen::Vector3i& dims, double resolution,
                             const Eigen::Vector3d& origin, const Eigen::Vector3d& frame_origin,
                             const Eigen::Matrix3d& R)
    : dims_(dims),
      resolution_(resolution),
      origin_(origin),
      frame_origin_(frame_origin),
      R_(R),
      occ_(static_cast<std::size_t>(dims.prod()), 0) {}

int OccupancyGrid::occupiedCount() const {
  return static_cast<int>(std::count(occ_.begin(), occ_.end(), std::uint8_t{1}));
}

Eigen::Vector3d OccupancyGrid::center(int idx) const {
  const Eigen::Vector3d q =
      origin_ + (cell(idx).cast<double>().array() + 0.5).matrix() * resolution_;
  return frame_origin_ + R_ * q;
}

std::optional<int> OccupancyGrid::cellOf(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = (R_.transpose() * (p - frame_origin_) - origin_) / resolution_;
  const Eigen::Vector3i c(static_cast<int>(std::floor(q[0])), static_cast<int>(std::floor(q[1])),
                          static_cast<int>(std::floor(q[2])));
  if (!inside(c)) return std::nullopt;
  return index(c[0], c[1], c[2]);
}

bool OccupancyGrid::lineOfSight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.25 * resolution_))));
  for (int s = 0; s <= n; ++s) {
    const auto c = cellOf(a + (b - a) * (static_cast<double>(s) / n));
    if (!c || occupied(*c)) return false;
  }
  return true;
}

OccupancyGrid buildOccupancyGrid(const Course& course, const GridOptions& opt) {
  if (!(opt.resolution > 0.0)) throw std::invalid_argument("grid resolution must be > 0");
  const Eigen::Vector3d& size = course.box.size();
  // Counted in floating point first: a huge box over a fine resolution overflows any integer.
  double cells_d = 1.0;
  for (int i = 0; i < 3; ++i) cells_d *= std::max(1.0, std::ceil(size[i] / opt.resolution - 1e-9));
  // Cells are indexed by int, whatever the configured limit.
  const std::int64_t limit = std::min<std::int64_t>(opt.max_cells, std::numeric_limits<int>::max());
  if (!(cells_d <= static_cast<double>(limit))) {
    char count[32];
    std::snprintf(count, sizeof count, "%.3g", cells_d);
    throw std::length_error(std::string("grid of ") + count + " cells exceeds the limit of " +
                            std::to_string(limit) + " (raise the limit or coarsen the resolution)");
  }
  Eigen::Vector3i dims;
  for (int i = 0; i < 3; ++i)
    dims[i] = std::max(1, static_cast<int>(std::ceil(size[i] / opt.resolution - 1e-9)));
  OccupancyGrid grid(dims, opt.resolution, -0.5 * size, course.box.center(), course.box.rotation());
  const double radius = course.vehicle.limits.radius;
  const double clearance = opt.clearance >= 0.0 ? opt.clearance : course.inflation() + radius;
  // The free balls around start and target (see header).
  const double relax = clearance + opt.resolution;
  const Eigen::Vector3d& s = course.start.position;
  const Eigen::Vector3d& g = course.target.position;

  // Cheap rejection per obstacle: a point farther than the clearance from the ellipse's
  // bounding rectangle or above top − clearance is free of it. (The rotations are computed
  // once: their sines and cosines were most of the grid's time.)
  std::vector<Eigen::Matrix2d> to_local;
  for (const auto& o : course.obstacles) to_local.push_back(o.toLocal());
  for (int idx = 0; idx < grid.size(); ++idx) {
    const Eigen::Vector3d p = grid.center(idx);
    double d = course.box.signedDistance(p);
    for (std::size_t j = 0; j < course.obstacles.size(); ++j) {
      const EllipticCylinder& o = course.obstacles[j];
      if (d < clearance) break;
      if (p[2] <= o.top_z - clearance) continue;
      const Eigen::Vector2d l = to_local[j] * (p.head<2>() - o.center);
      if (std::abs(l[0]) >= o.semi_axes[0] + clearance ||
          std::abs(l[1]) >= o.semi_axes[1] + clearance)
        continue;
      d = std::min(d, o.signedDistance(l, p[2]));
    }
    if (d >= clearance) continue;
    bool free_near_end = (p - s).norm() <= relax || (p - g).norm() <= relax;
    free_near_end = free_near_end && course.box.signedDistance(p) >= radius;
    for (const auto& o : course.obstacles)
      free_near_end = free_near_end && o.signedDistance(p) >= radius;
    grid.setOccupied(idx, !free_near_end);
  }
  return grid;
}

}  // namespace quadnav
