#include "quadnav/course/course.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace quadnav {

State StartSpec::state() const {
  State x;
  x << position, attitude_rad, velocity, rates;
  return x;
}

int TimingSpec::totalSteps() const {
  return static_cast<int>(std::lround((target_time + hold_time) / sample_time));
}
int TimingSpec::targetSteps() const {
  return static_cast<int>(std::lround(target_time / sample_time));
}

double Course::minGap() const {
  if (min_gap) return *min_gap;
  return computeMinGap(obstacles).value_or(kDefaultMinGap);
}

double Course::inflation() const { return obstacles.empty() ? 0.0 : minGap() / 3.0; }

bool Course::canFlyOver(const EllipticCylinder& o) const {
  double z_top, z_bottom;
  if (!box.verticalExtent(o.center[0], o.center[1], z_top, z_bottom)) return true;
  return z_top < o.top_z;
}

namespace {
Eigen::Vector3d boundaryPoint(const EllipticCylinder& e, double t) {
  const double lx = e.semi_axes[0] * std::cos(t), ly = e.semi_axes[1] * std::sin(t);
  const double c = std::cos(e.yaw_rad), s = std::sin(e.yaw_rad);
  return {e.center[0] + c * lx - s * ly, e.center[1] + s * lx + c * ly, 0.0};
}
}  // namespace

double ellipseGap(const EllipticCylinder& a, const EllipticCylinder& b) {
  // Containment of either centre means overlap; otherwise minimise the distance from a's
  // boundary to b over the boundary parameter: dense sampling, then golden-section refinement.
  const Eigen::Vector3d ca(a.center[0], a.center[1], 0.0), cb(b.center[0], b.center[1], 0.0);
  if (a.ellipseLevel(cb) < 1.0 || b.ellipseLevel(ca) < 1.0) return 0.0;
  constexpr int kSamples = 720;
  const double step = 2.0 * std::numbers::pi / kSamples;
  auto dist = [&](double t) { return b.horizontalSignedDistance(boundaryPoint(a, t)); };
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kSamples; ++i) {
    const double d = dist(i * step);
    if (d < best_d) best_d = d, best = i;
  }
  double lo = (best - 1) * step, hi = (best + 1) * step;
  const double phi = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int it = 0; it < 60; ++it) {
    const double m1 = hi - phi * (hi - lo), m2 = lo + phi * (hi - lo);
    if (dist(m1) < dist(m2))
      hi = m2;
    else
      lo = m1;
  }
  best_d = std::min(best_d, dist(0.5 * (lo + hi)));
  return std::max(0.0, best_d);
}

std::optional<double> computeMinGap(const std::vector<EllipticCylinder>& obstacles) {
  if (obstacles.size() < 2) return std::nullopt;
  // Pairs by a lower bound on their gap (centre distance less both circumscribed radii),
  // nearest first: once the bound reaches the smallest gap found, no later pair can be smaller
  // (ellipseGap samples the boundary, so it never falls below the true gap either).
  struct Pair {
    double bound;
    std::size_t i, j;
  };
  std::vector<Pair> pairs;
  pairs.reserve(obstacles.size() * (obstacles.size() - 1) / 2);
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    for (std::size_t j = i + 1; j < obstacles.size(); ++j) {
      const EllipticCylinder &a = obstacles[i], &b = obstacles[j];
      const double d = std::hypot(a.center[0] - b.center[0], a.center[1] - b.center[1]);
      pairs.push_back({d - a.semi_axes.maxCoeff() - b.semi_axes.maxCoeff(), i, j});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& p, const Pair& q) {
    return p.bound < q.bound || (p.bound == q.bound && (p.i < q.i || (p.i == q.i && p.j < q.j)));
  });
  double gap = std::numeric_limits<double>::infinity();
  for (const Pair& p : pairs) {
    if (p.bound >= gap) break;
    gap = std::min(gap, ellipseGap(obstacles[p.i], obstacles[p.j]));
  }
  return gap;
}

}  // namespace quadnav
