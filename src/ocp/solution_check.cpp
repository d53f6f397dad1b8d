#include "quadnav/ocp/solution_check.hpp"

#include <algorithm>

#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

std::vector<Eigen::Vector3d> DenseTrajectory::positions() const {
  std::vector<Eigen::Vector3d> p(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) p[i] = x[i].head<3>();
  return p;
}

DenseTrajectory resimulateIntervals(const Trajectory& tr, const Params& theta, double t0,
                                    int substeps) {
  DenseTrajectory d;
  const double h = tr.dt / substeps;
  for (int k = 0; k < tr.intervals(); ++k) {
    State x = tr.x[k];
    for (int s = 0; s < substeps; ++s) {
      d.t.push_back(t0 + k * tr.dt + s * h);
      d.x.push_back(x);
      x = discreteStep<double, double>(x, tr.u[k], theta, h);
    }
  }
  d.t.push_back(t0 + tr.intervals() * tr.dt);
  d.x.push_back(tr.x.back());
  return d;
}

SolutionCheck checkSolution(const Course& course, const Trajectory& tr, const Params& theta,
                            double t0, int substeps) {
  SolutionCheck c;
  const DenseTrajectory d = resimulateIntervals(tr, theta, t0, substeps);
  c.clearance = checkTrajectory(course, d.t, d.positions(), course.vehicle.limits.radius);
  const double eps = course.target.tolerance;
  for (std::size_t i = 0; i < d.t.size(); ++i) {
    if (d.t[i] < course.timing.target_time - 1e-9) continue;
    const double e = (d.x[i].head<3>() - course.target.position).cwiseAbs().maxCoeff() - eps;
    c.terminal_excess = std::max(c.terminal_excess, e);
    if (e > 0.0) c.terminal_ok = false;
  }
  const double uh = hoverThrust(theta);
  for (int k = 0; k < tr.intervals(); ++k) {
    const State xn = discreteStep<double, double>(tr.x[k], tr.u[k], theta, tr.dt);
    c.max_defect = std::max(c.max_defect, (xn - tr.x[k + 1]).cwiseAbs().maxCoeff());
    c.max_total_thrust = std::max(c.max_total_thrust, tr.u[k].sum());
    c.effort += (tr.u[k].array() - uh).square().sum();
  }
  if (tr.intervals() > 0) c.effort /= tr.intervals();
  c.thrust_excess = std::max(0.0, c.max_total_thrust - course.vehicle.limits.total_thrust_max);
  return c;
}

}  // namespace quadnav
