#include "quadnav/ocp/open_loop.hpp"

namespace quadnav {

OpenLoopSolution solveOpenLoop(const Course& course, const OcpOptions& options,
                               const Trajectory& guess, OcpSolver& solver, int max_iterations) {
  MultipleShootingProblem problem(course, options);
  problem.configure(course.timing.totalSteps(), 0.0, course.start.state(), course.vehicle.params);
  PrimalDual start;
  start.z = problem.pack(guess);
  OpenLoopSolution out;
  solver.reserve(problem);  // as the closed loop does before its first step (not timed)
  out.result = solver.solveOcp(problem, start, SolveRequest{max_iterations, false});
  out.trajectory = problem.unpack(out.result.solution.z);
  out.dimensions = problem.dimensions();
  return out;
}

nlohmann::json solveSummary(const Course& c, const OpenLoopSolution& ol, const SolutionCheck& chk,
                            const SolveSetup& setup) {
  const SolveResult& r = ol.result;
  const nlohmann::json threads =
      setup.riccati_threads > 0 ? nlohmann::json(setup.riccati_threads) : nlohmann::json(nullptr);
  nlohmann::json s{{"status", std::string(toString(r.status))},
                   {"success", r.converged() && chk.ok()},
                   {"iterations", r.iterations},
                   {"qp_iterations", r.qp_iterations},
                   {"solve_time_s", r.solve_time_s},
                   {"objective", r.objective},
                   {"max_constraint_violation", r.max_constraint_violation},
                   {"solver", setup.solver},
                   {"hessian", setup.hessian},
                   {"riccati_threads", threads},
                   {"solver_status", r.solver_status},
                   {"course", c.name},
                   {"horizon", ol.trajectory.intervals()},
                   {"variables", ol.dimensions.variables},
                   {"constraints", ol.dimensions.constraints},
                   {"guess", setup.guess},
                   {"collision_free", chk.clearance.collisionFree()},
                   {"min_clearance_m", chk.clearance.min_clearance},
                   {"terminal_window_held", chk.terminal_ok},
                   {"terminal_excess_m", chk.terminal_excess},
                   {"max_defect", chk.max_defect},
                   {"effort", chk.effort},
                   {"max_total_thrust", chk.max_total_thrust},
                   {"total_thrust_excess", chk.thrust_excess},
                   {"effort_weight", setup.effort_weight}};
  if (chk.clearance.first_violation)
    s["first_violation"] = {{"what", chk.clearance.first_violation->what},
                            {"t", chk.clearance.first_violation->t},
                            {"depth_m", chk.clearance.first_violation->depth}};
  if (setup.plan)
    s["planner"] = {{"length_m", setup.plan->length},
                    {"expanded", setup.plan->expanded},
                    {"time_s", setup.plan->grid_time_s + setup.plan->search_time_s}};
  return s;
}

}  // namespace quadnav
