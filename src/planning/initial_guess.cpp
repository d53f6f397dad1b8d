#include "quadnav/planning/initial_guess.hpp"

#include <algorithm>

namespace quadnav {

namespace {
Trajectory fromPositions(const Polyline& pos, double dt, double u_hover) {
  Trajectory tr;
  tr.dt = dt;
  tr.x.resize(pos.size(), State::Zero());
  for (std::size_t k = 0; k < pos.size(); ++k) tr.x[k].head<3>() = pos[k];
  tr.u.assign(pos.empty() ? 0 : pos.size() - 1, Input::Constant(u_hover));
  return tr;
}
}  // namespace

Trajectory guessAlongPath(const Polyline& path, int N, double dt, double u_hover) {
  return fromPositions(resampleByArcLength(path, N), dt, u_hover);
}

Trajectory guessReachAndHold(const Polyline& path, int N, int n_reach, double dt, double u_hover) {
  n_reach = std::clamp(n_reach, 1, N);
  Polyline pos = resampleByArcLength(path, n_reach);
  pos.resize(N + 1, path.back());
  return fromPositions(pos, dt, u_hover);
}

Trajectory guessStraightLine(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int N,
                             int n_reach, double dt, double u_hover) {
  return guessReachAndHold(Polyline{from, to}, N, n_reach, dt, u_hover);
}

Trajectory courseGuess(const Course& course, const Polyline& path, int margin_steps) {
  const int N = course.timing.totalSteps();
  const int n_reach = course.timing.targetSteps() - margin_steps;
  const double dt = course.timing.sample_time, uh = hoverThrust(course.vehicle.params);
  if (path.empty())
    return guessStraightLine(course.start.position, course.target.position, N, n_reach, dt, uh);
  return guessReachAndHold(path, N, n_reach, dt, uh);
}

}  // namespace quadnav
