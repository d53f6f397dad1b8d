#include "quadnav/sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "quadnav/common/log.hpp"
#include "quadnav/model/discrete_model.hpp"

namespace quadnav {

void setDelay(ClosedLoopOptions& o, const std::string& text) {
  if (text == "none") {
    o.delay = DelayMode::kNone;
    return;
  }
  if (text == "measured") {
    o.delay = DelayMode::kMeasured;
    return;
  }
  std::size_t used = 0;
  int d = 0;
  try {
    d = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || d < 1 || d > 100)
    throw std::invalid_argument(
        text + ": expected none, measured or a whole number of steps from 1 to 100");
  o.delay = DelayMode::kSteps;
  o.delay_steps = d;
}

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

  // Delay compensation: the inputs already sent for the next d steps, and the guess shifted to
  // the first solve's time t_d.
  const int d = opt.delay == DelayMode::kSteps ? std::max(1, opt.delay_steps) : 0;
  std::deque<Input> pending(d, Input::Constant(hoverThrust(nominal)));
  Trajectory delayed_guess = guess;
  if (d > 0 && static_cast<int>(guess.u.size()) > d) {
    delayed_guess.x.erase(delayed_guess.x.begin(), delayed_guess.x.begin() + d);
    delayed_guess.u.erase(delayed_guess.u.begin(), delayed_guess.u.begin() + d);
  }
  Input previous_input = Input::Constant(hoverThrust(nominal));  // held under kMeasured

  Trajectory last_plan;  // the plan the applied inputs come from
  int plan_age = 0;      // control steps since last_plan was computed
  bool have_plan = false;
  int consecutive = 0;
  std::vector<Input> applied;
  applied.reserve(steps);
  out.steps.reserve(steps);

  for (int j = 0; j < steps; ++j) {
    const auto t0 = Clock::now();
    StepLog entry;
    entry.t = j * dt;
    entry.y = sensor.measure(plant.state());
    entry.measurement_rejected = !ekf.update(entry.y);
    if (entry.measurement_rejected)
      log::warning("step " + std::to_string(j) + ": measurement rejected (non-finite)");
    const State x_hat = opt.use_estimator ? ekf.state() : entry.y;
    const Params th_hat = opt.use_estimator ? ekf.params() : nominal;
    entry.x_est = ekf.state();
    entry.th_est = ekf.params();
    entry.th_std = ekf.paramStddev();

    // The state the new input will meet: x̂ predicted over the inputs already sent.
    State x_start = x_hat;
    for (const Input& up : pending) x_start = discreteStep<double, double>(x_start, up, th_hat, dt);
    NmpcStep s;
    if (x_start.allFinite()) {
      s = mpc.solve(j + d, x_start, th_hat, &delayed_guess);
    } else {
      s.result.status = SolveStatus::kFailure;
      s.result.solver_status = "invalid_state_estimate";
    }
    entry.status = s.result.status;
    entry.solver_status = s.result.solver_status;
    entry.iterations = s.result.iterations;
    entry.solve_time_s = s.result.solve_time_s;
    entry.prepare_s = s.result.prepare_time_s;
    entry.feedback_s = s.result.solve_time_s - s.result.prepare_time_s;
    entry.qp_iterations = s.result.qp_iterations;
    entry.horizon = s.horizon;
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
      entry.u = s.plan.u[0];
    } else {
      entry.fallback = true;
      ++out.fallbacks;
      out.max_consecutive_fallbacks = std::max(out.max_consecutive_fallbacks, ++consecutive);
      ++plan_age;
      if (have_plan && !last_plan.u.empty())
        entry.u = last_plan.u[std::min<std::size_t>(plan_age, last_plan.u.size() - 1)];
      else
        entry.u = Input::Constant(hoverThrust(th_hat));
      log::warning("step " + std::to_string(j) + ": solve " +
                   std::string(toString(s.result.status)) + " (" + s.result.solver_status + ")" +
                   (finite ? "" : " with non-finite values") + ", fallback to " +
                   (have_plan ? "the shifted previous plan" : "hover"));
    }
    entry.u = entry.u.cwiseMax(lim.thrust_min).cwiseMin(lim.thrust_max);
    if (d > 0) {  // the new input goes to the back of the queue; the front is applied now
      pending.push_back(entry.u);
      entry.u = pending.front();
      pending.pop_front();
    }
    applied.push_back(entry.u);

    Input u_plant = entry.u;
    if (opt.input_noise > 0.0) {
      for (int i = 0; i < kNu; ++i) u_plant[i] += opt.input_noise * input_normal(input_rng);
      u_plant = u_plant.cwiseMax(lim.thrust_min).cwiseMin(lim.thrust_max);
    }
    // Under kMeasured the previous input is held for the time until this input is ready
    // (whole plant sub-steps, rounded up); the EKF predicts with the input averaged over the
    // period. A preparation phase (RTI) runs before the measurement, so it does not count.
    const double ready_s =
        std::chrono::duration<double>(Clock::now() - t0).count() - entry.prepare_s;
    const int n = plant.substeps();
    const int held = opt.delay == DelayMode::kMeasured
                         ? std::min(n, static_cast<int>(std::ceil(ready_s / dt * n)))
                         : 0;
    Input held_input = previous_input;
    if (held > 0 && opt.input_noise > 0.0) {
      for (int i = 0; i < kNu; ++i) held_input[i] += opt.input_noise * input_normal(input_rng);
      held_input = held_input.cwiseMax(lim.thrust_min).cwiseMin(lim.thrust_max);
    }
    ekf.predict(held > 0 ? Input((previous_input * held + entry.u * (n - held)) / n) : entry.u);
    previous_input = entry.u;
    entry.step_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    entry.deadline_miss = entry.step_time_s > dt;
    if (entry.deadline_miss) ++out.deadline_misses;
    out.compute_total_s += entry.step_time_s;
    out.steps.push_back(entry);
    plant.step(held_input, held, u_plant);
    if (opt.progress) opt.progress(j + 1, steps);
  }
  if (out.max_consecutive_fallbacks >= 5)
    log::warning("the solver failed " + std::to_string(out.max_consecutive_fallbacks) +
                 " steps in a row");
  out.plant = plant.record();
  out.verdict = judgeFlight(course, out.plant, applied, true_params);
  return out;
}

}  // namespace quadnav
