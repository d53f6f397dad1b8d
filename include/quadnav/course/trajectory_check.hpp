#pragma once
// Dense check of a flown or predicted trajectory against a course's true geometry.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "quadnav/course/course.hpp"

namespace quadnav {

/// The first place where a trajectory leaves the free space.
struct Violation {
  double t = 0.0;      ///< time of the first violating sample [s]
  std::string what;    ///< "obstacles[2]" or "box face +x" (box axes, in the box frame)
  double depth = 0.0;  ///< how far inside the obstacle / outside the wall, at its deepest [m]
  double t_deepest = 0.0;
};

/// Clearances and violations of a sampled trajectory.
struct ClearanceReport {
  std::optional<Violation> first_violation;  ///< empty when collision free
  int violating_samples = 0;
  double min_clearance = 0.0;           ///< min over obstacles and walls (vehicle surface) [m]
  double min_obstacle_clearance = 0.0;  ///< +inf without obstacles
  double min_wall_clearance = 0.0;
  double t_min_clearance = 0.0;
  bool collisionFree() const { return !first_violation.has_value(); }
};

/// Checks every sample (t_i, p_i): inside the box and outside every obstacle, both by the
/// vehicle radius plus `margin` (obstacles also grown by `margin`; 0 for the true geometry).
ClearanceReport checkTrajectory(const Course& course, const std::vector<double>& t,
                                const std::vector<Eigen::Vector3d>& p, double radius,
                                double margin = 0.0);

/// Name of a box face: "box face -x", ..., "box face +z" (axes of the box frame).
std::string boxFaceName(int face);

}  // namespace quadnav
