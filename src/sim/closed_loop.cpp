#include "quadnav/sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>

#include "quadnav/report/log.hpp"

namespace quadnav {

FlightResult flyClosedLoop(const Course& course, const Params& true_params, const Trajectory& guess,
                           const ClosedLoopOptions& opt, OcpSolver& solver) {
  using Clock = std::chrono::steady_clock;
  FlightResult out;
  out.true_params = true_params;
  const double dt = course.timing.sample_time;
  const int steps = course.timing.totalSteps();
  const VehicleLimits& lim = course.vehicle.limits;
  const Params& nominal = course.vehicle.params;

  Plant plant(course.start.state(), true_params, dt, opt.plant_substeps);
  Sensor sensor(opt.noise, opt.seed);
  std::mt19937_64 input_rng(opt.seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> input_normal(0.0, 1.0);
  Ekf ekf(course.start.state(), nominal, opt.ekf, dt);
  Nmpc mpc(course, opt.nmpc, solver);

  Trajectory last_plan;  // the plan the applied inputs come from
  int plan_age = 0;      // control steps since last_plan was computed
  bool have_plan = false;
  int consecutive = 0;
  std::vector<Input> applied;
  applied.reserve(steps);
  out.steps.reserve(steps);

  for (int j = 0; j < steps; ++j) {
    const auto t0 = Clock::now();
    StepLog log;
    log.t = j * dt;
    log.y = sensor.measure(plant.state());
    log.measurement_rejected = !ekf.update(log.y);
    if (log.measurement_rejected)
      log::warning("step " + std::to_string(j) + ": measurement rejected (non-finite)");
    const State x_hat = opt.use_estimator ? ekf.state() : log.y;
    const Params th_hat = opt.use_estimator ? ekf.params() : nominal;
    log.x_est = ekf.state();
    log.th_est = ekf.params();
    log.th_std = ekf.paramStddev();

    NmpcStep s;
    if (x_hat.allFinite()) {
      s = mpc.solve(j, x_hat, th_hat, &guess);
    } else {
      s.result.status = SolveStatus::kFailure;
      s.result.solver_status = "invalid_state_estimate";
    }
    log.status = s.result.status;
    log.solver_status = s.result.solver_status;
    log.iterations = s.result.iterations;
    log.solve_time_s = s.result.solve_time_s;
    log.horizon = s.horizon;
    if (j == 0) out.first_plan = s.plan;

    // A plan is applied only when every number in it is finite, whatever status the solver
    // claims (a backend bug or a NaN in the model must not reach the rotors).
    const bool finite = s.result.solution.z.allFinite() && !s.plan.u.empty();
    const bool usable_cap = s.result.status == SolveStatus::kIterationCap &&
                            s.result.max_constraint_violation <= opt.capped_violation_max;
    if (finite && (s.result.converged() || usable_cap)) {
      last_plan = s.plan;
      plan_age = 0;
      have_plan = true;
      consecutive = 0;
      if (usable_cap) ++out.capped_applied;
      log.u = s.plan.u[0];
    } else {
      log.fallback = true;
      ++out.fallbacks;
      out.max_consecutive_fallbacks = std::max(out.max_consecutive_fallbacks, ++consecutive);
      ++plan_age;
      if (have_plan && !last_plan.u.empty())
        log.u = last_plan.u[std::min<std::size_t>(plan_age, last_plan.u.size() - 1)];
      else
        log.u = Input::Constant(hoverThrust(th_hat));
      log::warning("step " + std::to_string(j) + ": solve " +
                   std::string(toString(s.result.status)) + " (" + s.result.solver_status + ")" +
                   (finite ? "" : " with non-finite values") + ", fallback to " +
                   (have_plan ? "the shifted previous plan" : "hover"));
    }
    log.u = log.u.cwiseMax(lim.thrust_min).cwiseMin(lim.thrust_max);
    applied.push_back(log.u);

    Input u_plant = log.u;
    if (opt.input_noise > 0.0) {
      for (int i = 0; i < kNu; ++i) u_plant[i] += opt.input_noise * input_normal(input_rng);
      u_plant = u_plant.cwiseMax(lim.thrust_min).cwiseMin(lim.thrust_max);
    }
    ekf.predict(log.u);
    log.step_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    out.compute_total_s += log.step_time_s;
    out.steps.push_back(log);
    plant.step(u_plant);
  }
  if (out.max_consecutive_fallbacks >= 5)
    log::warning("the solver failed " + std::to_string(out.max_consecutive_fallbacks) +
                 " steps in a row");
  out.plant = plant.record();
  out.verdict = judgeFlight(course, out.plant, applied, true_params);
  return out;
}

}  // namespace quadnav
