#include <gtest/gtest.h>

#include "quadnav/course/course_reader.hpp"
#include "quadnav/model/discrete_model.hpp"
#include "quadnav/ocp/nmpc.hpp"
#include "quadnav/ocp/open_loop.hpp"
#include "quadnav/ocp/solution_check.hpp"
#include "quadnav/planning/initial_guess.hpp"
#include "quadnav/solvers/ipopt_solver.hpp"
#include "quadnav/solvers/riccati_solver.hpp"
#include "tests/bundled_courses.hpp"

namespace quadnav {
namespace {

using testing::astarGuess;
using testing::bundledCourse;

// The open-loop solve of `quadnav solve` on every bundled course: converged, and collision free
// and inside the terminal window when re-simulated densely between the nodes.
class CourseSolve : public ::testing::TestWithParam<const char*> {};

TEST_P(CourseSolve, ConvergesAndHoldsOnDenseResimulation) {
  const Course c = bundledCourse(GetParam());
  IpoptSolver solver;
  const OpenLoopSolution s = solveOpenLoop(c, OcpOptions{}, astarGuess(c), solver, 200);
  ASSERT_TRUE(s.result.converged()) << s.result.solver_status;
  EXPECT_LT(s.result.max_constraint_violation, 1e-3);
  const SolutionCheck chk = checkSolution(c, s.trajectory, c.vehicle.params, 0.0);
  EXPECT_TRUE(chk.clearance.collisionFree())
      << chk.clearance.first_violation->what << " at " << chk.clearance.first_violation->t
      << " s, depth " << chk.clearance.first_violation->depth;
  EXPECT_TRUE(chk.terminal_ok) << "excess " << chk.terminal_excess;
  EXPECT_LT(chk.max_defect, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Courses, CourseSolve,
                         ::testing::Values("default", "rotated", "flyover", "narrow10", "maze"));

TEST(CourseSolve, EffortWeightZeroWorks) {
  const Course c = bundledCourse("default");
  OcpOptions o;
  o.effort_weight = 0.0;
  IpoptSolver solver;
  const OpenLoopSolution s = solveOpenLoop(c, o, astarGuess(c), solver, 200);
  ASSERT_TRUE(s.result.converged()) << s.result.solver_status;
  EXPECT_TRUE(checkSolution(c, s.trajectory, c.vehicle.params, 0.0).ok());
}

TEST(CourseSolve, SoftThrustLimitIsRespectedOrPenalised) {
  Course c = bundledCourse("default");
  c.vehicle.limits.total_thrust_max = 1.95;  // hover needs 1.892 N
  ASSERT_TRUE(MultipleShootingProblem(c, OcpOptions{}).thrustLimitActive());
  IpoptSolver solver;
  const OpenLoopSolution s = solveOpenLoop(c, OcpOptions{}, astarGuess(c), solver, 200);
  ASSERT_TRUE(s.result.converged()) << s.result.solver_status;
  const SolutionCheck chk = checkSolution(c, s.trajectory, c.vehicle.params, 0.0);
  // The exact penalty keeps the total within the limit up to the solver tolerance.
  EXPECT_LT(chk.thrust_excess, 1e-2);
  EXPECT_TRUE(chk.ok());
}

// The shrinking-horizon NMPC on the nominal model with exact state feedback: warm starts are
// cheaper than the cold solve, and the loop ends in the terminal window.
TEST(Nmpc, NominalShrinkingHorizonLoopReachesTheTarget) {
  const Course c = bundledCourse("default");
  IpoptSolver solver;
  NmpcOptions opt;
  Nmpc mpc(c, opt, solver);
  const Trajectory guess = astarGuess(c);
  State x = c.start.state();
  const int steps = c.timing.totalSteps();
  int cold_iterations = 0, warm_iterations = 0, warm_steps = 0;
  for (int j = 0; j < steps; ++j) {
    const NmpcStep s = mpc.solve(j, x, c.vehicle.params, &guess);
    EXPECT_EQ(s.horizon, std::max(steps - j, opt.min_horizon));
    ASSERT_NE(s.result.status, SolveStatus::kFailure) << "step " << j;
    if (j == 0) {
      EXPECT_FALSE(s.warm);
      cold_iterations = s.result.iterations;
    } else {
      EXPECT_TRUE(s.warm);
      warm_iterations += s.result.iterations;
      ++warm_steps;
    }
    x = discreteStep<double, double>(x, s.plan.u[0], c.vehicle.params, c.timing.sample_time);
    if (j + 1 >= c.timing.targetSteps()) {
      EXPECT_LE((x.head<3>() - c.target.position).cwiseAbs().maxCoeff(), c.target.tolerance) << j;
    }
  }
  EXPECT_LT(static_cast<double>(warm_iterations) / warm_steps, 0.5 * cold_iterations);
}

// A cold solve stopped at its cap is continued by the next step, warm, from its barrier
// parameter, within the warm cap, and not started over cold.
TEST(Nmpc, AWarmStepContinuesACappedColdSolveInsteadOfRestartingIt) {
  const Course c = bundledCourse("narrow10");
  RiccatiSolver solver;
  NmpcOptions opt;
  opt.cold_max_iterations = 5;
  Nmpc mpc(c, opt, solver);
  const Trajectory guess = astarGuess(c);
  const NmpcStep first = mpc.solve(0, c.start.state(), c.vehicle.params, &guess);
  ASSERT_EQ(first.result.status, SolveStatus::kIterationCap);
  const NmpcStep next = mpc.solve(1, first.plan.x[1], c.vehicle.params);
  EXPECT_TRUE(next.warm);
  EXPECT_FALSE(next.retried);
  EXPECT_EQ(solver.statistics().initial_mu, first.result.solution.barrier);
  EXPECT_LE(next.result.iterations, opt.warm_max_iterations);
}

}  // namespace
}  // namespace quadnav
