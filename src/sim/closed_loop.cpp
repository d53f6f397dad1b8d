#include "quadnav/sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <optional>
#include <stdexcept>

#include "quadnav/common/log.hpp"
#include "quadnav/model/discrete_model.hpp"
#include "quadnav/ocp/hover_lqr.hpp"
#include "quadnav/sim/faults.hpp"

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

namespace {
// `g` without its first `steps` intervals (the guess of a cold solve at that step).
Trajectory shiftedBy(const Trajectory& g, int steps) {
  Trajectory out = g;
  const int n = std::min<int>(steps, static_cast<int>(g.u.size()) - 1);
  if (n > 0) {
    out.x.erase(out.x.begin(), out.x.begin() + n);
    out.u.erase(out.u.begin(), out.u.begin() + n);
  }
  return out;
}

std::optional<HoverLqr> makeLqr(const Params& theta, double dt, const VehicleLimits& lim) {
  try {
    return HoverLqr(theta, dt, lim);
  } catch (const std::runtime_error& e) {
    log::warning(std::string("no LQR fallback: ") + e.what());
    return std::nullopt;
  }
}
}  // namespace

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
  if (opt.presolve_iterations > 0) {
    // The vehicle waits at its start (hover inputs already sent over a delay), θ̂ as before any
    // measurement: the first control step's problem as it will be, but for the noise.
    const auto t_presolve = Clock::now();
    State x_first = course.start.state();
    for (const Input& up : pending)
      x_first = discreteStep<double, double>(x_first, up, nominal, dt);
    const NmpcStep p = mpc.presolve(d, x_first, nominal, delayed_guess, opt.presolve_iterations);
    out.presolve_s = std::chrono::duration<double>(Clock::now() - t_presolve).count();
    out.presolve_iterations = p.result.iterations;
    out.presolve_status = p.result.solver_status;
    out.compute_total_s += out.presolve_s;
    if (!mpc.warm())
      log::warning("presolve " + std::string(toString(p.result.status)) + " (" +
                   p.result.solver_status + "): the first control step starts cold");
  }

  FaultInjector faults(opt.faults, opt.seed, dt);
  State last_y = course.start.state();  // the last measurement delivered
  std::optional<HoverLqr> lqr;          // the fallback's gain, from θ̂ when a fallback begins
  Eigen::Vector3d hold_point = course.start.position;
  bool holding = false;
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
    // θ̂ before this measurement (a random walk's prediction keeps it): what RTI prepares with.
    const Params th_prior = opt.use_estimator ? ekf.params() : nominal;
    if (faults.deliver(entry.y, entry.outlier)) {
      last_y = entry.y;
      const int detected = ekf.faultsDetected();
      entry.measurement_rejected = !ekf.update(entry.y);
      entry.nis = ekf.lastNis();
      entry.fault_detected = ekf.faultsDetected() > detected;
      if (entry.fault_detected)
        log::info("step " + std::to_string(j) +
                  ": the measurement fails the chi2 gate but fits a sudden change of the "
                  "estimated conditions: taken as a fault (NIS " +
                  std::to_string(entry.nis) + ")");
      if (entry.measurement_rejected) {
        ++out.measurements_rejected;
        if (entry.y.allFinite())
          log::info("step " + std::to_string(j) + ": measurement rejected by the chi2 gate (NIS " +
                    std::to_string(entry.nis) + ")");
        else
          log::warning("step " + std::to_string(j) + ": measurement rejected (non-finite)");
      }
    } else {
      entry.dropped = true;
      entry.nis = std::numeric_limits<double>::quiet_NaN();
      entry.y.setConstant(std::numeric_limits<double>::quiet_NaN());
      ++out.dropouts;
    }
    if (entry.outlier) ++out.outliers;
    const State x_hat = opt.use_estimator ? ekf.state() : last_y;
    const Params th_hat = opt.use_estimator ? ekf.params() : nominal;
    entry.x_est = ekf.state();
    entry.th_est = ekf.params();
    entry.th_std = ekf.paramStddev();

    // The state the new input will meet: x̂ predicted over the inputs already sent.
    State x_start = x_hat;
    for (const Input& up : pending) x_start = discreteStep<double, double>(x_start, up, th_hat, dt);
    // An estimate the controller may use: the filter not lost, the prediction in the model
    // (the EKF never holds a non-finite θ̂).
    const bool estimate_ok = !(opt.use_estimator && ekf.lost()) && inModelDomain(x_start);
    // After reseed_after failed steps in a row, drop the warm start: the next solve is cold
    // from a fresh guess (from the current state when the caller gives one).
    if (opt.reseed_after > 0 && consecutive > 0 && consecutive % opt.reseed_after == 0 &&
        estimate_ok) {
      mpc.reset();
      entry.reseeded = true;
      ++out.reseeds;
      log::warning("step " + std::to_string(j) + ": " + std::to_string(consecutive) +
                   " failed steps in a row, the solver is re-seeded");
    }
    Trajectory cold_guess;
    if (!mpc.warm()) {
      if (entry.reseeded && opt.reseed_guess)
        cold_guess = opt.reseed_guess(j + d, x_start);
      else
        cold_guess = shiftedBy(delayed_guess, j);
    }
    NmpcStep s;
    if (estimate_ok) {
      s = mpc.solve(j + d, x_start, th_hat, &cold_guess, &th_prior);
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
    entry.cold_restart = s.retried || s.result.restarted_cold;
    out.cold_restarts += entry.cold_restart;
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
      holding = false;
    } else {
      entry.fallback = true;
      ++out.fallbacks;
      out.max_consecutive_fallbacks = std::max(out.max_consecutive_fallbacks, ++consecutive);
      ++plan_age;
      // A stabilising feedback on the estimate, never an open-loop replay: LQR about hover
      // with θ̂ tracks the last plan for a while, then brakes to and holds a point.
      if (consecutive == 1 || !lqr) lqr = makeLqr(th_hat, dt, lim);
      // (Holding: it has stopped tracking last_plan, for its age or its distance.)
      bool track = have_plan && !holding && plan_age < opt.fallback_track_steps &&
                   plan_age < static_cast<int>(last_plan.u.size());
      if (track) {
        const State e = x_start - last_plan.x[plan_age];
        const double off_p = e.head<3>().cwiseAbs().maxCoeff();
        const double off_tilt = std::max(std::abs(e[kRoll]), std::abs(e[kPitch]));
        if (off_p > opt.fallback_track_position_error || off_tilt > opt.fallback_track_tilt_error) {
          track = false;
          hold_point = x_start.head<3>();
          holding = true;
          char line[160];
          std::snprintf(line, sizeof line,
                        "step %d: %.2f m and %.2f rad of tilt off the tracked plan: the fallback "
                        "brakes and holds instead",
                        j, off_p, off_tilt);
          log::warning(line);
        }
      }
      if (!lqr || !estimate_ok) {
        entry.u = hoverInput(th_hat);
        entry.input_source = "hover";
      } else if (track) {
        entry.u = lqr->track(x_start, last_plan.x[plan_age], last_plan.u[plan_age]);
        hold_point = last_plan.x[plan_age].head<3>();
        entry.input_source = "track";
      } else {
        if (!holding) {
          if (!have_plan) hold_point = x_start.head<3>();
          holding = true;
        }
        entry.u = lqr->hold(x_start, hold_point);
        entry.input_source = "hold";
      }
      log::warning("step " + std::to_string(j) + ": solve " +
                   std::string(toString(s.result.status)) + " (" + s.result.solver_status + ")" +
                   (finite ? "" : " with non-finite values") + ", fallback: " +
                   (entry.input_source == "track"  ? "LQR tracking the last plan"
                    : entry.input_source == "hold" ? "LQR holding"
                                                   : "hover thrust"));
    }
    // The last guard before the rotors: a non-finite input (an overflow in the feedback) is
    // replaced by the hover thrust.
    if (!entry.u.allFinite()) {
      log::warning("step " + std::to_string(j) + ": non-finite input, hover thrust instead");
      entry.u = hoverInput(th_hat);
      entry.input_source = "hover";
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
    // period. A preparation phase (RTI) that runs before the measurement does not count, nor a
    // warm-up after the input was known.
    const double ready_s = std::chrono::duration<double>(Clock::now() - t0).count() -
                           (mpc.preparesBeforeMeasurement() ? entry.prepare_s : s.result.warm_up_s);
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
    plant.setWind(faults.wind());
    plant.setRotors(faults.rotors(entry.t));
    if (!plant.step(held_input, held, u_plant)) {
      // The vehicle tumbled out of the model: the flight ends with the last whole period.
      out.violation_input = entry.input_source;
      log::warning("step " + std::to_string(j) + ": the vehicle tumbled (pitch ±90° at t = " +
                   std::to_string(*plant.tumbledAt()) + " s): the flight ends");
      break;
    }
    entry.deadline_miss = entry.step_time_s > dt;
    if (entry.deadline_miss) ++out.deadline_misses;
    out.compute_total_s += entry.step_time_s;
    out.steps.push_back(entry);
    if (opt.progress) opt.progress(j + 1, steps);
  }
  if (out.max_consecutive_fallbacks >= 5)
    log::warning("the solver failed " + std::to_string(out.max_consecutive_fallbacks) +
                 " steps in a row");
  out.plant = plant.record();
  out.final_params = plant.params();
  out.faults_detected = ekf.faultsDetected();
  out.estimator_reinitialisations = ekf.reinitialisations();
  applied.resize(out.steps.size());
  out.verdict = judgeFlight(course, out.plant, applied, true_params, plant.tumbledAt());
  const int flown = static_cast<int>(out.steps.size());
  if (const auto& f = out.verdict.clearance.first_violation; f && flown > 0) {
    // The sample at t ends the period [k T_s, (k + 1) T_s) that contains it (t = 0 is step 0).
    const int k = std::clamp(static_cast<int>(std::ceil(f->t / dt - 1e-9)) - 1, 0, flown - 1);
    out.violation_input = out.steps[k].input_source;
  }
  return out;
}

}  // namespace quadnav
