#include "quadnav/sim/flight_check.hpp"

#include <algorithm>
#include <cstdio>

namespace quadnav {

namespace {
// A failure message: printf-style `f` with up to three numbers.
std::string message(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}
}  // namespace

FlightVerdict judgeFlight(const Course& course, const PlantRecord& rec,
                          const std::vector<Input>& applied, const Params& true_params,
                          std::optional<double> tumbled_at) {
  FlightVerdict v;
  v.tumbled_at_s = tumbled_at;
  if (tumbled_at)
    v.failures.push_back(
        message("the vehicle tumbled at t = %.2f s (pitch reached 90 deg, where "
                "the model's Euler angles end): the flight stops at t = %.2f s",
                *tumbled_at, rec.t.empty() ? 0.0 : rec.t.back()));
  const double radius = course.true_vehicle.limits.radius;
  v.clearance = checkTrajectory(course, rec.t, rec.positions(), radius);
  if (const auto& f = v.clearance.first_violation) {
    const bool wall = f->what.rfind("box", 0) == 0;
    v.failures.push_back(
        (wall ? "left the box through " + f->what : "collision with " + f->what) +
        message(" at t = %.2f s (deepest %.4f m at t = %.2f s)", f->t, f->depth, f->t_deepest));
  }
  const double Tt = course.timing.target_time, Te = course.timing.hold_time;
  const double eps = course.target.tolerance, tol_t = 1e-9 * std::max(1.0, Tt + Te);
  std::optional<double> first_out;
  bool covered_end = false;
  for (std::size_t i = 0; i < rec.t.size(); ++i) {
    const double e = (rec.x[i].head<3>() - course.target.position).cwiseAbs().maxCoeff();
    const bool inside = e <= eps;
    if (rec.t[i] >= Tt - tol_t && rec.t[i] <= Tt + Te + tol_t) {
      v.max_target_error = std::max(v.max_target_error, e);
      if (!inside && !first_out) first_out = rec.t[i];
      if (rec.t[i] >= Tt + Te - tol_t) covered_end = true;
    }
  }
  // Arrival: the earliest sample after which every sample up to T_t + T_e is inside.
  for (std::size_t i = rec.t.size(); i-- > 0;) {
    if (rec.t[i] > Tt + Te + tol_t) continue;
    const double e = (rec.x[i].head<3>() - course.target.position).cwiseAbs().maxCoeff();
    if (e > eps) break;
    v.reached_at_s = rec.t[i];
  }
  if (first_out) {
    v.failures.push_back(
        message("target window missed at t = %.2f s: |p - target|inf up to %.4f m > %.4f m",
                *first_out, v.max_target_error, eps));
  }
  if (!covered_end)
    v.failures.push_back(message("the flight ended at t = %.2f s, before T_t + T_e = %.2f s",
                                 rec.t.empty() ? 0.0 : rec.t.back(), Tt + Te));
  const double uh = hoverThrust(true_params);
  for (const Input& u : applied) {
    v.effort += (u.array() - uh).square().sum();
    v.max_total_thrust = std::max(v.max_total_thrust, u.sum());
    if (u.sum() > course.vehicle.limits.total_thrust_max + 1e-12) ++v.thrust_limit_steps;
  }
  if (!applied.empty()) v.effort /= static_cast<double>(applied.size());
  v.total_thrust_excess =
      std::max(0.0, v.max_total_thrust - course.vehicle.limits.total_thrust_max);
  v.success = v.failures.empty();
  return v;
}

}  // namespace quadnav
