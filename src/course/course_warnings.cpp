#include "quadnav/course/course_warnings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace quadnav {

namespace {
// How deep a chord of length L between two points on a convex boundary can reach inside it,
// at most: the sagitta of a circle of the boundary's smallest curvature radius r, and up to the
// half-width `half` when the chord is longer than 2r.
double chordDepth(double L, double r, double half) {
  if (L >= 2.0 * r) return half;
  return std::min(half, r - std::sqrt(r * r - 0.25 * L * L));
}
}  // namespace

std::vector<std::string> timingWarnings(const Course& c, int margin_steps) {
  std::vector<std::string> out;
  char line[512];
  const auto& v = c.vehicle;
  // A lower bound on the travel time: no acceleration beats thrust plus gravity, and the
  // target only needs to be reached within ε (starting with the start's speed).
  const double a_max =
      4.0 * v.params[kThrustGain] * v.limits.thrust_max / v.params[kMass] + v.params[kGravity];
  const double d =
      std::max(0.0, (c.target.position - c.start.position).norm() - c.target.tolerance);
  const double v0 = c.start.velocity.norm();
  const double t_min = (-v0 + std::sqrt(v0 * v0 + 2.0 * a_max * d)) / a_max;
  if (c.timing.target_time < t_min) {
    std::snprintf(line, sizeof line,
                  "target_time %.3g s is shorter than the fastest possible travel (%.3g s for "
                  "%.3g m at up to %.3g m/s^2): the target cannot be reached in time",
                  c.timing.target_time, t_min, d, a_max);
    out.emplace_back(line);
  }
  // The nodes' spacing at the mean speed this timing needs (an accelerate-then-brake flight
  // peaks near twice it), against the inflated ellipses' sharpest curvature b'^2 / a'.
  const double window_time = c.timing.windowTime(margin_steps);
  if (window_time <= 0.0 || c.obstacles.empty()) return out;
  const double rho = c.inflation();
  const double mean = d / window_time, L = mean * c.timing.sample_time;
  std::string cut;
  for (std::size_t i = 0; i < c.obstacles.size(); ++i) {
    const Eigen::Vector2d axes = c.obstacles[i].inflated(rho + v.limits.radius).semi_axes;
    const double a = axes.maxCoeff(), b = axes.minCoeff();
    if (chordDepth(L, b * b / a, b) > rho)
      cut += (cut.empty() ? "[" : ", [") + std::to_string(i) + "]";
  }
  if (!cut.empty()) {
    std::snprintf(line, sizeof line,
                  "%.3g m to the NMPC's window at %.3g s is %.2g m/s on average (about twice "
                  "that at the peak): nodes %.2g m apart or more, and the NMPC constrains the "
                  "nodes only; between two of them the flight can cut past the inflation (rho = "
                  "%.3g m) of obstacles %s (README, \"Obstacles at the nodes\")",
                  d, window_time, mean, L, rho, cut.c_str());
    out.emplace_back(line);
  }
  return out;
}

}  // namespace quadnav
