#include "quadnav/ocp/nmpc.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace quadnav {

Nmpc::Nmpc(const Course& course, const NmpcOptions& options, OcpSolver& solver)
    : course_(course), opt_(options), solver_(solver), problem_(course, options.ocp) {
  // The solver's workspaces for the longest horizon, before the first control step.
  problem_.configure(horizonAt(0), 0.0, course.start.state(), course.vehicle.params);
  solver_.reserve(problem_);
}

int Nmpc::horizonAt(int j) const {
  if (opt_.horizon == HorizonMode::kReceding) return std::max(1, opt_.receding_length);
  return std::max({course_.timing.totalSteps() - j, opt_.min_horizon, 1});
}

NmpcStep Nmpc::solve(int j, const State& x, const Params& theta, const Trajectory* guess,
                     const Params* prior_theta) {
  return solveStep(j, x, theta, guess, prior_theta, opt_.cold_max_iterations);
}

NmpcStep Nmpc::presolve(int j, const State& x, const Params& theta, const Trajectory& guess,
                        int max_iterations) {
  reset();
  NmpcStep step = solveStep(j, x, theta, &guess, nullptr, max_iterations);
  if (has_previous_) presolved_step_ = j;
  return step;
}

NmpcStep Nmpc::solveStep(int j, const State& x, const Params& theta, const Trajectory* guess,
                         const Params* prior_theta, int cold_max_iterations) {
  NmpcStep step;
  step.horizon = horizonAt(j);
  const double t0 = j * course_.timing.sample_time;
  problem_.configure(step.horizon, t0, x, theta);
  if (guess && !guess->x.empty() && !has_previous_ && opt_.horizon == HorizonMode::kReceding) {
    reference_.clear();
    for (const State& g : guess->x) reference_.push_back(g.head<3>());
    reference_j0_ = j;
  }
  const bool pull = opt_.horizon == HorizonMode::kReceding && !reference_.empty() &&
                    !problem_.stages().inTerminalWindow(step.horizon);
  if (pull) {
    const int i =
        std::clamp(j + step.horizon - reference_j0_, 0, static_cast<int>(reference_.size()) - 1);
    problem_.setTerminalReference(&reference_[i]);
  } else {
    problem_.setTerminalReference(nullptr);
  }
  PrimalDual start;
  SolveRequest req;
  req.steps_follow = true;
  if (has_previous_) {
    if (j == presolved_step_) {
      start = std::move(previous_);  // the same problem: unshifted, x_0 measured
      start.z.head<kNx>() = x;
    } else {
      start = problem_.shift(previous_, previous_N_);
      req.shifted = true;
    }
    presolved_step_ = -1;
    // Its storage serves the solver's result: kept to the end of the step, it made the first
    // warm step take fresh heap pages (19-28 page faults, 10-15 µs each on these machines).
    previous_ = {};
    req.warm_start = opt_.warm_start;
    // (Continuing an unfinished solve too: with twice the warm cap, the steps after a capped
    // cold solve were the longest of the dense courses' flights.)
    req.max_iterations = opt_.warm_max_iterations;
  } else {
    if (!guess) throw std::invalid_argument("Nmpc::solve: a cold solve needs an initial guess");
    start.z = problem_.pack(*guess);
    req.max_iterations = cold_max_iterations;
  }
  if (!opt_.warm_start) start = PrimalDual{start.z, {}, {}, {}};
  step.warm = req.warm_start && start.hasDuals();
  // RTI prepares a warm step before the measurement arrives: with the θ̂ known then.
  const bool prepared = step.warm && prior_theta && solver_.preparesBeforeMeasurement();
  if (prepared) problem_.configure(step.horizon, t0, x, *prior_theta);
  step.result = solver_.solveOcp(problem_, start, req);
  // A warm start at a small barrier parameter can stall far from the new optimum (after a
  // large change of θ̂, say): solve once more from the same primal point, cold — unless the
  // warm start continued an unfinished solve and only reached its cap again.
  // (Not when the solver already solved it cold from that point: a retry would repeat it.)
  // Nor when it stopped at its cap within retry_min_violation: it is on its way, and a cold
  // retry from the same primal point retraces its path (flyover seed 5, step 24: 20 + 20
  // iterations to the same objective); the next step continues it.
  const bool on_its_way = step.result.status == SolveStatus::kIterationCap &&
                          step.result.max_constraint_violation <= opt_.retry_min_violation;
  const bool stalled = !step.result.restarted_cold && !on_its_way &&
                       (previous_converged_ || step.result.status == SolveStatus::kFailure ||
                        step.result.status == SolveStatus::kInfeasible);
  // A continuing solve that failed is retried within what is left of its cap, so that no step
  // takes more than a warm solve and its retry.
  const int retry_budget =
      previous_converged_ ? req.max_iterations : req.max_iterations - step.result.iterations;
  if (step.warm && opt_.cold_retry && !step.result.converged() && stalled && retry_budget > 0) {
    PrimalDual primal{start.z, {}, {}, {}};
    if (prepared) problem_.configure(step.horizon, t0, x, theta);
    SolveResult retry = solver_.solveOcp(problem_, primal, SolveRequest{retry_budget, false, true});
    // The result kept is the better of the two; its times and iterations are both solves'.
    auto addCosts = [](SolveResult& to, const SolveResult& from) {
      to.solve_time_s += from.solve_time_s;
      to.prepare_time_s += from.prepare_time_s;
      to.warm_up_s += from.warm_up_s;
      to.iterations += from.iterations;
    };
    if (retry.converged() ||
        retry.max_constraint_violation < step.result.max_constraint_violation) {
      addCosts(retry, step.result);
      step.result = std::move(retry);
    } else {
      addCosts(step.result, retry);
    }
    step.retried = true;
  }
  step.plan = problem_.unpack(step.result.solution.z);
  // Keep the returned point (the last iterate when capped) to warm start the next step, unless
  // it is unusable; then the next step shifts the last usable one again.
  if (step.result.solution.z.allFinite() && step.result.status != SolveStatus::kFailure) {
    previous_ = step.result.solution;
    previous_N_ = step.horizon;
    has_previous_ = true;
    previous_converged_ = step.result.converged();
  } else if (has_previous_) {
    previous_ = start;
    previous_N_ = step.horizon;
  }
  return step;
}

}  // namespace quadnav
