#pragma once
// Initial guesses for the multiple-shooting problem from a planned path.
#include "quadnav/model/trajectory.hpp"
#include "quadnav/planning/path.hpp"

namespace quadnav {

/// Eq. (4) of the design: node k sits at the k-th of N + 1 arc-length-equidistant points of
/// `path`; angles, velocities and rates zero; every input at hover thrust `u_hover`.
Trajectory guessAlongPath(const Polyline& path, int N, double dt, double u_hover);

/// The variant that reaches the end of `path` at node `n_reach` (≤ N) and holds it there: nodes
/// 0..n_reach follow the path equidistantly, nodes n_reach..N sit at its end.
Trajectory guessReachAndHold(const Polyline& path, int N, int n_reach, double dt, double u_hover);

/// The straight line from the path's first to its last point, as guessReachAndHold does
/// (the design's baseline without A*).
Trajectory guessStraightLine(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int N,
                             int n_reach, double dt, double u_hover);

/// The guess a course's first solve starts from: `path` (or the straight line when empty)
/// reached `margin_steps` steps before the target time and held until T_t + T_e, at the
/// hover thrust of the course's vehicle. N = totalSteps().
Trajectory courseGuess(const Course& course, const Polyline& path, int margin_steps);

}  // namespace quadnav
