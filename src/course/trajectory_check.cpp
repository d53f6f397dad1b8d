#include "quadnav/course/trajectory_check.hpp"

#include <limits>

namespace quadnav {

std::string boxFaceName(int face) {
  static const char* names[] = {"box face -x", "box face +x", "box face -y",
                                "box face +y", "box face -z", "box face +z"};
  return names[face];
}

ClearanceReport checkTrajectory(const Course& course, const std::vector<double>& t,
                                const std::vector<Eigen::Vector3d>& p, double radius,
                                double margin) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  ClearanceReport rep;
  rep.min_clearance = rep.min_obstacle_clearance = rep.min_wall_clearance = inf;
  const double keep = radius + margin;
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Worst intrusion at this sample, over walls and obstacles.
    double worst = 0.0;
    std::string what;
    const double wall = course.box.signedDistance(p[i]) - keep;
    rep.min_wall_clearance = std::min(rep.min_wall_clearance, wall);
    if (wall < 0.0) worst = -wall, what = boxFaceName(course.box.nearestFace(p[i]));
    double sample_min = wall;
    for (std::size_t j = 0; j < course.obstacles.size(); ++j) {
      const double d = course.obstacles[j].signedDistance(p[i]) - keep;
      rep.min_obstacle_clearance = std::min(rep.min_obstacle_clearance, d);
      sample_min = std::min(sample_min, d);
      if (d < 0.0 && -d > worst) worst = -d, what = "obstacles[" + std::to_string(j) + "]";
    }
    if (sample_min < rep.min_clearance) rep.min_clearance = sample_min, rep.t_min_clearance = t[i];
    if (worst > 0.0) {
      ++rep.violating_samples;
      if (!rep.first_violation)
        rep.first_violation = Violation{t[i], what, worst, t[i]};
      else if (rep.first_violation->what == what && worst > rep.first_violation->depth)
        rep.first_violation->depth = worst, rep.first_violation->t_deepest = t[i];
    }
  }
  return rep;
}

}  // namespace quadnav
