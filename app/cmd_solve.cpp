// `quadnav solve COURSE --out DIR`: one open-loop optimisation from the start state over the
// whole horizon, seeded by the A* guess.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "control_options.hpp"
#include "limits.hpp"
#include "quadnav/common/log.hpp"
#include "quadnav/course/course_reader.hpp"
#include "quadnav/course/course_warnings.hpp"
#include "quadnav/ocp/open_loop.hpp"
#include "quadnav/ocp/solution_check.hpp"
#include "quadnav/report/csv.hpp"
#include "quadnav/report/files.hpp"

namespace quadnav::app {

namespace {

// A one-off open-loop solve may take longer than the closed loop's first step (45).
constexpr int kOpenLoopMaxIterations = 200;

struct SolveArgs {
  std::string course;
  std::string out;
  ControlArgs control;
};

int runSolve(const SolveArgs& a) {
  applyLogLevel(a.control);
  const Course c = loadLimitedCourse(a.course);
  const NmpcOptions nopt = nmpcOptions(a.control);
  const std::unique_ptr<OcpSolver> solver = makeSolver(a.control);
  PlanResult plan;
  Trajectory guess;
  std::string why;
  // Planned first: a grid over --max-grid-cells is bad input, and bad input writes nothing.
  if (!firstGuess(c, a.control, plan, guess, why)) {
    std::cerr << a.course << ": " << why << "\n";
    return kExitMissionFailed;
  }
  if (!a.out.empty()) prepareOutputDirectory(a.out, {"solution.csv", "summary.json"});
  for (const std::string& w : timingWarnings(c, nopt.ocp.terminal_margin_steps)) log::warning(w);
  const int N = c.timing.totalSteps();
  const OpenLoopSolution ol = solveOpenLoop(c, nopt.ocp, guess, *solver, nopt.cold_max_iterations);
  const SolveResult& r = ol.result;
  const Trajectory& sol = ol.trajectory;
  const SolutionCheck chk = checkSolution(c, sol, c.vehicle.params, 0.0);
  const bool success = r.converged() && chk.ok();

  const std::string qp =
      r.qp_iterations > 0 ? " (" + std::to_string(r.qp_iterations) + " QP iterations)" : "";
  std::printf("solve    %s (%s): %d iterations%s, %.1f ms, objective %.6g, max violation %.2e\n",
              std::string(toString(r.status)).c_str(), r.solver_status.c_str(), r.iterations,
              qp.c_str(), 1e3 * r.solve_time_s, r.objective, r.max_constraint_violation);
  std::printf("problem  N = %d, %d variables, %d constraints, guess %s\n", N,
              ol.dimensions.variables, ol.dimensions.constraints, a.control.guess.c_str());
  std::printf(
      "check    dense re-simulation (10 sub-steps per interval): %s, min clearance %.4f m, "
      "terminal window %s (excess %.2e m), max defect %.2e\n",
      chk.clearance.collisionFree() ? "collision free" : "COLLISION", chk.clearance.min_clearance,
      chk.terminal_ok ? "held" : "MISSED", chk.terminal_excess, chk.max_defect);
  if (!chk.clearance.collisionFree())
    std::printf("         first violation: %s at t = %.2f s, depth %.4f m\n",
                chk.clearance.first_violation->what.c_str(), chk.clearance.first_violation->t,
                chk.clearance.first_violation->depth);
  std::printf("effort   %.6g N^2 per step, max total thrust %.4f N (soft limit %.4f N)\n",
              chk.effort, chk.max_total_thrust, c.vehicle.limits.total_thrust_max);

  if (!a.out.empty()) {
    std::vector<double> t(sol.x.size());
    for (std::size_t k = 0; k < t.size(); ++k) t[k] = k * sol.dt;
    SolveSetup setup;
    setup.solver = a.control.solver;
    setup.hessian = hessianFor(a.control);
    setup.riccati_threads = riccatiThreads(a.control);
    setup.guess = a.control.guess;
    setup.effort_weight = nopt.ocp.effort_weight;
    if (a.control.guess == "astar") setup.plan = &plan;
    const nlohmann::json s = solveSummary(c, ol, chk, setup);
    writeFileAtomic(a.out + "/solution.csv", stateInputCsv(t, sol.x, sol.u));
    writeFileAtomic(a.out + "/summary.json", s.dump(2) + "\n");
    std::printf("wrote    %s/solution.csv, %s/summary.json\n", a.out.c_str(), a.out.c_str());
  }
  if (!success) {
    std::cerr << a.course << ": "
              << (!r.converged()
                      ? "the solver did not converge (" + r.solver_status + ")"
                      : std::string("the solution violates a constraint when re-simulated"))
              << "\n";
    return kExitMissionFailed;
  }
  return kExitOk;
}

}  // namespace

void addSolveCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("solve", "One open-loop NMPC optimisation over the whole horizon");
  auto a = std::make_shared<SolveArgs>();
  cmd->add_option("course", a->course, "Course file (quadnav-course/1 JSON)")->required();
  cmd->add_option("--out", a->out, "Directory for solution.csv and summary.json");
  a->control.cold_iterations = kOpenLoopMaxIterations;
  addControlOptions(cmd, a->control, false);
  cmd->callback([&action, a] { action = [a] { return runSolve(*a); }; });
}

}  // namespace quadnav::app
