#pragma once
// Checks an optimised trajectory the way a flight is judged: densely, between the nodes.
#include <vector>

#include "quadnav/course/trajectory_check.hpp"
#include "quadnav/model/trajectory.hpp"

namespace quadnav {

/// A trajectory re-simulated densely: every interval integrated from its node with its input.
struct DenseTrajectory {
  std::vector<double> t;
  std::vector<State> x;
  std::vector<Eigen::Vector3d> positions() const;
};

/// Integrates each interval k from x_k with u_k over `substeps` RK4 sub-steps (θ as given);
/// t starts at t0. The defect at the end of each interval is the solver's, not drift.
DenseTrajectory resimulateIntervals(const Trajectory& tr, const Params& theta, double t0,
                                    int substeps);

struct SolutionCheck {
  ClearanceReport clearance;      ///< against the true (un-inflated) course geometry
  bool terminal_ok = true;        ///< every dense sample with t ≥ T_t inside the window
  double terminal_excess = 0.0;   ///< largest |p − target|∞ − ε over those samples [m]
  double max_defect = 0.0;        ///< largest ‖x_{k+1} − RK4(x_k, u_k)‖∞ over the nodes
  double max_total_thrust = 0.0;  ///< max_k Σu_k [N]
  double thrust_excess = 0.0;     ///< max(0, max Σu_k − total_thrust_max) [N]
  double effort = 0.0;            ///< mean_k Σ_i (u_k,i − u_hover)² [N²]
  bool ok() const { return clearance.collisionFree() && terminal_ok; }
};

/// Re-simulates `tr` (nodes from time t0) with `substeps` per interval and checks it against
/// the course: box and obstacles with the vehicle radius, and the terminal window from T_t on.
SolutionCheck checkSolution(const Course& course, const Trajectory& tr, const Params& theta,
                            double t0, int substeps = 10);

}  // namespace quadnav
