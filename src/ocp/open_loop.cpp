#include "quadnav/ocp/open_loop.hpp"

namespace quadnav {

OpenLoopSolution solveOpenLoop(const Course& course, const OcpOptions& options,
                               const Trajectory& guess, OcpSolver& solver, int max_iterations) {
  MultipleShootingProblem problem(course, options);
  problem.configure(course.timing.totalSteps(), 0.0, course.start.state(), course.vehicle.params);
  PrimalDual start;
  start.z = problem.pack(guess);
  OpenLoopSolution out;
  out.result = solver.solveOcp(problem, start, SolveRequest{max_iterations, false});
  out.trajectory = problem.unpack(out.result.solution.z);
  out.dimensions = problem.dimensions();
  return out;
}

}  // namespace quadnav
