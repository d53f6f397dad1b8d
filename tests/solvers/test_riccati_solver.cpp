#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <tuple>

#include "quadnav/course/course_reader.hpp"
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

// Tight tolerances (1e-8) and the `more` options.
RiccatiOptions tight(std::initializer_list<const char*> more = {}) {
  RiccatiOptions o;
  for (const char* kv : {"tol=1e-8", "constr_viol_tol=1e-8", "dual_inf_tol=1e-8",
                         "compl_inf_tol=1e-8", "acceptable_iter=0"})
    setRiccatiOption(o, kv);
  for (const char* kv : more) setRiccatiOption(o, kv);
  return o;
}

IpoptSettings tightIpopt() {
  IpoptSettings s = defaultIpoptSettings();
  for (const char* k : {"tol", "constr_viol_tol", "dual_inf_tol", "compl_inf_tol"})
    s.options.push_back({k, "1e-8"});
  s.options.push_back({"acceptable_iter", "0"});
  return s;
}

// A bundled course's whole-horizon problem at its start, and its A* guess as a cold start.
struct CourseProblem {
  Course course;
  MultipleShootingProblem problem;
  PrimalDual start;
  explicit CourseProblem(const char* name)
      : course(bundledCourse(name)), problem(course, OcpOptions{}) {
    problem.configure(course.timing.totalSteps(), 0.0, course.start.state(), course.vehicle.params);
    start.z = problem.pack(astarGuess(course));
  }
};

// The open-loop solve of a bundled course from the A* guess: converged, and the plan holds when
// re-simulated densely (the same check as the IPOPT backend's).
void expectConvergesAndHolds(const char* course, const RiccatiOptions& options) {
  const Course c = bundledCourse(course);
  RiccatiSolver solver(options);
  const OpenLoopSolution s = solveOpenLoop(c, OcpOptions{}, astarGuess(c), solver, 200);
  ASSERT_EQ(s.result.status, SolveStatus::kSuccess) << s.result.solver_status;
  EXPECT_LT(s.result.max_constraint_violation, 1e-3);
  const SolutionCheck chk = checkSolution(c, s.trajectory, c.vehicle.params, 0.0);
  EXPECT_TRUE(chk.ok()) << "collision free " << chk.clearance.collisionFree() << ", terminal "
                        << chk.terminal_ok;
}

// Every bundled course, default options and exact Hessian, and with the slack reset of the
// closed loop (slack_reset=on).
class RiccatiCourse : public ::testing::TestWithParam<const char*> {};

TEST_P(RiccatiCourse, ConvergesAndHoldsOnDenseResimulation) {
  expectConvergesAndHolds(GetParam(), RiccatiOptions{});
}

TEST_P(RiccatiCourse, ConvergesAndHoldsOnDenseResimulationWithTheSlackReset) {
  RiccatiOptions o;
  setRiccatiOption(o, "slack_reset=on");
  expectConvergesAndHolds(GetParam(), o);
}

INSTANTIATE_TEST_SUITE_P(Courses, RiccatiCourse,
                         ::testing::Values("default", "rotated", "flyover", "narrow10", "maze"));

// A warm start far from feasible — here the next step's problem with a 30 % lighter vehicle,
// every shifted input now far from hover — is solved cold from its primal point at once, bit for
// bit as that cold solve; with warm_max_infeasibility=1e20 it is solved warm.
TEST(RiccatiSolver, AWarmStartFarFromFeasibleIsSolvedColdFromItsPrimalPoint) {
  const Course c = bundledCourse("default");
  const int N = c.timing.totalSteps();
  MultipleShootingProblem p(c, OcpOptions{});
  p.configure(N, 0.0, c.start.state(), c.vehicle.params);
  RiccatiSolver solver;
  const SolveResult first = solver.solveOcp(p, PrimalDual{p.pack(astarGuess(c)), {}, {}, {}},
                                            SolveRequest{200, false, true});
  ASSERT_TRUE(first.converged()) << first.solver_status;
  EXPECT_FALSE(first.restarted_cold);
  MultipleShootingProblem next(c, OcpOptions{});
  Params lighter = c.vehicle.params;
  lighter[kMass] *= 0.7;
  next.configure(N - 1, c.timing.sample_time, p.unpack(first.solution.z).x[1], lighter);
  const PrimalDual warm = next.shift(first.solution, N);
  const SolveRequest request{20, true, true};
  const SolveResult a = solver.solveOcp(next, warm, request);
  EXPECT_TRUE(a.restarted_cold);
  EXPECT_EQ(solver.statistics().initial_mu, RiccatiOptions{}.mu_init);
  const SolveResult cold =
      solver.solveOcp(next, PrimalDual{warm.z, {}, {}, {}}, SolveRequest{20, false, true});
  EXPECT_FALSE(cold.restarted_cold);
  EXPECT_EQ(a.solution.z, cold.solution.z);
  EXPECT_EQ(a.iterations, cold.iterations);
  RiccatiOptions never;
  setRiccatiOption(never, "warm_max_infeasibility=1e20");
  RiccatiSolver warm_always(never);
  const SolveResult b = warm_always.solveOcp(next, warm, request);
  EXPECT_FALSE(b.restarted_cold);
  EXPECT_EQ(warm_always.statistics().initial_mu,
            std::max(RiccatiOptions{}.warm_mu_init, warm.barrier));
  EXPECT_NE(a.solution.z, b.solution.z);
}

// By default (mu_strategy=loop) Mehrotra's probing sets μ in cold solves that control steps
// follow, bit for bit as `probing`, and a solve alone keeps the monotone rule, bit for bit as
// `monotone`; in the closed loop's setting it takes the maze from 101 iterations to 40.
TEST(RiccatiSolver, ProbingIsTheClosedLoopsColdSolvesByDefault) {
  const CourseProblem f("maze");
  const MultipleShootingProblem& p = f.problem;
  const PrimalDual& cold = f.start;
  RiccatiOptions probing, monotone;
  setRiccatiOption(probing, "mu_strategy=probing");
  setRiccatiOption(monotone, "mu_strategy=monotone");
  RiccatiSolver loop, with(probing), without(monotone);
  const SolveResult alone = loop.solveOcp(p, cold, SolveRequest{200, false, false});
  const SolveResult in_loop = loop.solveOcp(p, cold, SolveRequest{200, false, true});
  const SolveResult a = with.solveOcp(p, cold, SolveRequest{200, false, true});
  const int probed = with.statistics().probing_steps;
  const double final_mu = with.statistics().final_mu;
  const SolveResult b = without.solveOcp(p, cold, SolveRequest{200, false, true});
  const SolveResult d = without.solveOcp(p, cold, SolveRequest{200, false, false});
  ASSERT_TRUE(a.converged()) << a.solver_status;
  ASSERT_TRUE(b.converged()) << b.solver_status;
  EXPECT_EQ(in_loop.solution.z, a.solution.z);
  EXPECT_EQ(alone.solution.z, d.solution.z);
  EXPECT_GT(probed, 0);
  EXPECT_LT(a.iterations, b.iterations * 3 / 4) << a.iterations << " against " << b.iterations;
  EXPECT_NEAR(a.objective, b.objective, 0.02 * b.objective);
  // A warm start from it resumes where one from a monotone solve would: at 1.5e-4 (the monotone
  // path's last μ above its floor), not below.
  EXPECT_NEAR(a.solution.barrier, std::max(final_mu, 1.504e-4), 1e-7);
  // A warm start keeps the monotone rule: the same steps with either strategy.
  const SolveResult wa = with.solveOcp(p, a.solution, SolveRequest{20, true, true});
  const SolveResult wb = without.solveOcp(p, a.solution, SolveRequest{20, true, true});
  EXPECT_EQ(wa.solution.z, wb.solution.z);
  EXPECT_EQ(with.statistics().probing_steps, 0);
}

// By default (slack_reset=loop) the reset is on in solves that control steps follow and off in
// a solve alone, bit for bit as `on` and `off`; on the maze it saves iterations (154 → 101).
TEST(RiccatiSolver, TheSlackResetIsTheClosedLoopsByDefault) {
  const CourseProblem f("maze");
  const MultipleShootingProblem& p = f.problem;
  const PrimalDual& cold = f.start;
  // μ by the monotone rule, every row and zero initial multipliers in all of them.
  RiccatiOptions loop_reset, on, off;
  for (RiccatiOptions* o : {&loop_reset, &on, &off}) {
    setRiccatiOption(*o, "mu_strategy=monotone");
    setRiccatiOption(*o, "screen=off");
    setRiccatiOption(*o, "constr_mult_init=off");
  }
  setRiccatiOption(on, "slack_reset=on");
  setRiccatiOption(off, "slack_reset=off");
  RiccatiSolver loop(loop_reset), with(on), without(off);
  const SolveResult alone = loop.solveOcp(p, cold, SolveRequest{200, false, false});
  const SolveResult in_loop = loop.solveOcp(p, cold, SolveRequest{200, false, true});
  const SolveResult a = with.solveOcp(p, cold, SolveRequest{200, false, false});
  const SolveResult b = without.solveOcp(p, cold, SolveRequest{200, false, true});
  ASSERT_TRUE(a.converged()) << a.solver_status;
  ASSERT_TRUE(b.converged()) << b.solver_status;
  EXPECT_EQ(alone.solution.z, b.solution.z);
  EXPECT_EQ(alone.iterations, b.iterations);
  EXPECT_EQ(in_loop.solution.z, a.solution.z);
  EXPECT_EQ(in_loop.iterations, a.iterations);
  EXPECT_LT(a.iterations, b.iterations);
  EXPECT_LT(a.max_constraint_violation, 1e-3);
}

// By default (screen=loop) far obstacle rows are left out in solves that control steps follow
// and kept in a solve alone, bit for bit as `on` and `off`.
TEST(RiccatiSolver, LeavingFarRowsOutIsTheClosedLoopsByDefault) {
  const CourseProblem f("maze");
  const MultipleShootingProblem& p = f.problem;
  const PrimalDual& cold = f.start;
  RiccatiOptions on, off;
  setRiccatiOption(on, "screen=on");
  setRiccatiOption(off, "screen=off");
  RiccatiSolver loop{RiccatiOptions{}}, with(on), without(off);
  const SolveResult alone = loop.solveOcp(p, cold, SolveRequest{200, false, false});
  EXPECT_EQ(loop.statistics().rows_left_out, 0);
  const SolveResult in_loop = loop.solveOcp(p, cold, SolveRequest{200, false, true});
  EXPECT_GT(loop.statistics().rows_left_out, 0);
  const SolveResult a = with.solveOcp(p, cold, SolveRequest{200, false, true});
  const SolveResult b = without.solveOcp(p, cold, SolveRequest{200, false, false});
  ASSERT_TRUE(a.converged()) << a.solver_status;
  EXPECT_EQ(in_loop.solution.z, a.solution.z);
  EXPECT_EQ(alone.solution.z, b.solution.z);
  EXPECT_EQ(alone.iterations, b.iterations);
}

// The maze's stages carry 27 obstacle rows each, a few of them within a metre of the plan. Left
// out, the solve still ends at the whole problem's optimum: at tight tolerances the objective of
// the solve with every row, and every row satisfied, those left out included.
TEST(RiccatiSolver, LeavingFarRowsOutReachesTheWholeProblemsOptimum) {
  const Course c = bundledCourse("maze");
  const Trajectory g = astarGuess(c);
  RiccatiSolver a(tight({"screen=on"})), b(tight({"screen=off"}));
  const OpenLoopSolution sa = solveOpenLoop(c, OcpOptions{}, g, a, 1000);
  ASSERT_EQ(sa.result.status, SolveStatus::kSuccess) << sa.result.solver_status;
  EXPECT_GT(a.statistics().rows_left_out, 2000);  // of 120 × 27
  EXPECT_LT(sa.result.max_constraint_violation, 1e-8);
  const OpenLoopSolution sb = solveOpenLoop(c, OcpOptions{}, g, b, 1000);
  ASSERT_EQ(sb.result.status, SolveStatus::kSuccess) << sb.result.solver_status;
  EXPECT_EQ(b.statistics().rows_left_out, 0);
  EXPECT_NEAR(sa.result.objective, sb.result.objective, 1e-4 * sb.result.objective);
}

// With a small radius the solve's steps carry the positions past rows left out at the start:
// they are put back before a step can reach them, and the plan clears every obstacle when
// re-simulated densely. (Zero initial multipliers, as in the loop: with the least-squares ones
// this solve stops at its cap of 200, docs/ocp.md.)
TEST(RiccatiSolver, RowsLeftOutArePutBackBeforeAStepCanReachThem) {
  const Course c = bundledCourse("maze");
  RiccatiOptions o;
  setRiccatiOption(o, "screen=on");
  setRiccatiOption(o, "screen_radius=0.2");
  setRiccatiOption(o, "constr_mult_init=off");
  RiccatiSolver solver(o);
  const OpenLoopSolution s = solveOpenLoop(c, OcpOptions{}, astarGuess(c), solver, 200);
  ASSERT_EQ(s.result.status, SolveStatus::kSuccess) << s.result.solver_status;
  EXPECT_GT(solver.statistics().rows_admitted, 0);
  EXPECT_LT(s.result.max_constraint_violation, 1e-3);
  const SolutionCheck chk = checkSolution(c, s.trajectory, c.vehicle.params, 0.0);
  EXPECT_TRUE(chk.ok()) << "collision free " << chk.clearance.collisionFree();
}

// On the forest (76 obstacles) the solve alone from the least-squares multipliers reaches a
// point where neither a step nor IPOPT's soft restoration helps (iteration 11, its Hessian
// regularised by δ ≈ 45): it starts cold again from there and converges within 2 % of IPOPT's
// optimum (0.627703 against 0.631153 at the defaults; the same 0.623907 at 1e-8). Without the
// restart it fails.
TEST(RiccatiSolver, AFailedLineSearchRestartsColdFromItsPoint) {
  const Course c = bundledCourse("forest");
  const Trajectory g = astarGuess(c);
  RiccatiSolver solver;
  const OpenLoopSolution s = solveOpenLoop(c, OcpOptions{}, g, solver, 200);
  ASSERT_EQ(s.result.status, SolveStatus::kSuccess) << s.result.solver_status;
  EXPECT_GE(solver.statistics().cold_restarts, 1);
  EXPECT_LT(s.result.max_constraint_violation, 1e-3);
  EXPECT_NEAR(s.result.objective, 0.631153, 0.02 * 0.631153);  // IPOPT's, docs/ocp.md's 2 %
  EXPECT_TRUE(checkSolution(c, s.trajectory, c.vehicle.params, 0.0).ok());
  RiccatiOptions none;
  setRiccatiOption(none, "cold_restarts=0");
  RiccatiSolver plain(none);
  const OpenLoopSolution f = solveOpenLoop(c, OcpOptions{}, g, plain, 200);
  EXPECT_EQ(f.result.status, SolveStatus::kFailure);
  EXPECT_EQ(f.result.solver_status, "line_search_failed");
  EXPECT_EQ(plain.statistics().cold_restarts, 0);
}

// At tight tolerances both solvers reach the same optimum on every bundled course.
class RiccatiVersusIpopt : public ::testing::TestWithParam<const char*> {};

TEST_P(RiccatiVersusIpopt, TightTolerancesReachTheSameObjective) {
  const Course c = bundledCourse(GetParam());
  const Trajectory g = astarGuess(c);
  RiccatiSolver riccati(tight());
  IpoptSolver ipopt(tightIpopt());
  const OpenLoopSolution a = solveOpenLoop(c, OcpOptions{}, g, riccati, 1000);
  const OpenLoopSolution b = solveOpenLoop(c, OcpOptions{}, g, ipopt, 1000);
  ASSERT_EQ(a.result.status, SolveStatus::kSuccess) << a.result.solver_status;
  ASSERT_EQ(b.result.status, SolveStatus::kSuccess) << b.result.solver_status;
  EXPECT_NEAR(a.result.objective, b.result.objective, 1e-4 * std::abs(b.result.objective));
  EXPECT_LT(a.result.max_constraint_violation, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Courses, RiccatiVersusIpopt,
                         ::testing::Values("default", "rotated", "flyover", "narrow10", "maze"));

// A cold solve of its own starts from IPOPT's least-squares multipliers; one that control steps
// follow, or one whose multipliers would exceed constr_mult_init_max, from zero (bit for bit the
// solve with constr_mult_init=off).
TEST(RiccatiSolver, AColdSolveAloneStartsFromLeastSquaresMultipliers) {
  const CourseProblem p("rotated");
  RiccatiOptions off, small;
  setRiccatiOption(off, "constr_mult_init=off");
  setRiccatiOption(small, "constr_mult_init_max=1e-12");
  auto first = [&](const RiccatiOptions& o, bool steps_follow) {
    RiccatiSolver solver(o);
    return solver.solveOcp(p.problem, p.start, SolveRequest{0, false, steps_follow});
  };
  const SolveResult ls = first(RiccatiOptions{}, false), zero = first(off, false);
  EXPECT_EQ(zero.solution.lambda.lpNorm<Eigen::Infinity>(), 0.0);
  EXPECT_GT(ls.solution.lambda.lpNorm<Eigen::Infinity>(), 1e-3);
  EXPECT_LE(ls.solution.lambda.lpNorm<Eigen::Infinity>(), 1000.0);
  EXPECT_EQ(ls.solution.z, zero.solution.z);  // only the multipliers
  EXPECT_EQ(first(small, false).solution.lambda, zero.solution.lambda);
  auto whole = [&](const RiccatiOptions& o, bool steps_follow) {
    RiccatiSolver solver(o);
    return solver.solveOcp(p.problem, p.start, SolveRequest{45, false, steps_follow});
  };
  const SolveResult loop = whole(RiccatiOptions{}, true), loop_off = whole(off, true);
  ASSERT_TRUE(loop.converged()) << loop.solver_status;
  EXPECT_EQ(loop.solution.z, loop_off.solution.z);
  EXPECT_EQ(loop.iterations, loop_off.iterations);
}

// IPOPT's second-order corrections (max_soc): tried where a full step is rejected, in solves
// that leave no row out; the solve still converges to a KKT point.
TEST(RiccatiSolver, SecondOrderCorrectionsOnlyWithEveryRowIn) {
  const Course c = bundledCourse("rotated");
  const Trajectory g = astarGuess(c);
  RiccatiSolver a(tight({"max_soc=4"})), b(tight({"max_soc=4", "screen=on"}));
  const OpenLoopSolution sa = solveOpenLoop(c, OcpOptions{}, g, a, 1000);
  ASSERT_EQ(sa.result.status, SolveStatus::kSuccess) << sa.result.solver_status;
  EXPECT_LT(sa.result.max_constraint_violation, 1e-7);
  EXPECT_GT(a.statistics().second_order_corrections, 0);
  const OpenLoopSolution sb = solveOpenLoop(c, OcpOptions{}, g, b, 1000);
  ASSERT_EQ(sb.result.status, SolveStatus::kSuccess) << sb.result.solver_status;
  EXPECT_GT(b.statistics().rows_left_out, 0);
  EXPECT_EQ(b.statistics().second_order_corrections, 0);
}

TEST(RiccatiSolver, GaussNewtonConvergesToTheSameSolutionAsTheExactHessian) {
  const Course c = bundledCourse("narrow10");
  const Trajectory g = astarGuess(c);
  RiccatiOptions gn = tight();
  gn.hessian = HessianApproximation::kGaussNewton;
  RiccatiSolver exact(tight()), approx(gn);
  const OpenLoopSolution a = solveOpenLoop(c, OcpOptions{}, g, exact, 1000);
  const OpenLoopSolution b = solveOpenLoop(c, OcpOptions{}, g, approx, 1000);
  ASSERT_TRUE(a.result.converged() && b.result.converged()) << b.result.solver_status;
  EXPECT_NEAR(a.result.objective, b.result.objective, 1e-4 * std::abs(a.result.objective));
  EXPECT_GT(b.result.iterations, a.result.iterations);  // linear, not quadratic, convergence
}

TEST(RiccatiSolver, WarmStartFromItsSolutionConvergesAtOnce) {
  CourseProblem f("default");
  const MultipleShootingProblem& p = f.problem;
  const PrimalDual& start = f.start;
  RiccatiSolver solver;
  const SolveResult cold = solver.solveOcp(p, start, SolveRequest{200, false});
  ASSERT_TRUE(cold.converged());
  const SolveResult warm = solver.solveOcp(p, cold.solution, SolveRequest{200, true});
  ASSERT_TRUE(warm.converged()) << warm.solver_status;
  EXPECT_LE(warm.iterations, 3);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-3 * cold.objective);
}

// The warm predictor is the tangential predictor: a shifted warm start whose x̂ moved from the
// previous plan's x_1 by δ is carried by the previous solve's Riccati gains to within O(δ²) of
// the new solution, where the shifted start alone is O(δ) away.
TEST(RiccatiSolver, TheWarmPredictorIsFirstOrderInTheMeasuredState) {
  const Course c = bundledCourse("default");
  const int N = c.timing.totalSteps();
  MultipleShootingProblem p(c, OcpOptions{});
  p.configure(N, 0.0, c.start.state(), c.vehicle.params);
  RiccatiSolver solver(tight());
  const SolveResult first =
      solver.solveOcp(p, PrimalDual{p.pack(astarGuess(c)), {}, {}, {}}, SolveRequest{200, false});
  ASSERT_TRUE(first.converged()) << first.solver_status;
  for (const double delta : {1e-3, 1e-2}) {
    State x1 = p.unpack(first.solution.z).x[1];
    x1[kPx] += delta;
    x1[kVz] -= delta;
    MultipleShootingProblem next(c, OcpOptions{});
    next.configure(N - 1, c.timing.sample_time, x1, c.vehicle.params);
    const PrimalDual shifted = next.shift(first.solution, N);
    SolveRequest look{0, true};  // no iteration: the start as the solver takes it
    look.shifted = true;
    RiccatiSolver again(tight());
    const SolveResult solved = again.solveOcp(next, shifted, SolveRequest{200, true});
    ASSERT_TRUE(solved.converged()) << solved.solver_status;
    solver.solveOcp(p, first.solution, SolveRequest{200, true});  // its factorisation again
    const SolveResult predicted = solver.solveOcp(next, shifted, look);
    EXPECT_TRUE(solver.statistics().predicted);
    const double before = (shifted.z - solved.solution.z).lpNorm<Eigen::Infinity>();
    const double after = (predicted.solution.z - solved.solution.z).lpNorm<Eigen::Infinity>();
    EXPECT_LT(after, 0.1 * before) << "delta " << delta << ": " << before << " -> " << after;
  }
  // Off, or beyond predictor_radius (0.03 by default), the start stays as shifted.
  for (const auto& [options, delta, predicts] :
       {std::tuple{tight({"warm_predictor=off"}), 1e-2, false}, std::tuple{tight(), 0.05, false},
        std::tuple{tight({"predictor_radius=1"}), 0.05, true}}) {
    RiccatiSolver s(options);
    s.solveOcp(p, first.solution, SolveRequest{200, true});
    MultipleShootingProblem next(c, OcpOptions{});
    State x1 = p.unpack(first.solution.z).x[1];
    x1[kPx] += delta;
    next.configure(N - 1, c.timing.sample_time, x1, c.vehicle.params);
    SolveRequest look{0, true};
    look.shifted = true;
    const PrimalDual shifted = next.shift(first.solution, N);
    const SolveResult kept = s.solveOcp(next, shifted, look);
    EXPECT_EQ(s.statistics().predicted, predicts) << delta;
    const double moved = (kept.solution.z - shifted.z).lpNorm<Eigen::Infinity>();
    if (predicts) {
      EXPECT_GT(moved, 1e-3);
    } else {
      EXPECT_LT(moved, 1e-5);
    }
  }
}

TEST(RiccatiSolver, IterationCapReturnsTheLastIterate) {
  const Course c = bundledCourse("narrow10");
  RiccatiSolver solver;
  const OpenLoopSolution s = solveOpenLoop(c, OcpOptions{}, astarGuess(c), solver, 5);
  EXPECT_EQ(s.result.status, SolveStatus::kIterationCap);
  EXPECT_EQ(s.result.iterations, 5);
  EXPECT_TRUE(s.result.solution.z.allFinite());
  EXPECT_EQ(s.trajectory.intervals(), c.timing.totalSteps());
}

// A solve hands its final barrier parameter on, and a warm start resumes there: far above
// warm_mu_init after a capped solve, at warm_mu_init or a little above after a converged one.
TEST(RiccatiSolver, AWarmStartFromACappedSolveResumesAtItsBarrierParameter) {
  CourseProblem f("narrow10");
  const MultipleShootingProblem& p = f.problem;
  const PrimalDual& start = f.start;
  RiccatiSolver solver;
  const SolveResult capped = solver.solveOcp(p, start, SolveRequest{10, false});
  ASSERT_EQ(capped.status, SolveStatus::kIterationCap);
  EXPECT_EQ(capped.solution.barrier, solver.statistics().final_mu);
  EXPECT_GT(capped.solution.barrier, solver.options().warm_mu_init);
  const SolveResult resumed = solver.solveOcp(p, capped.solution, SolveRequest{200, true});
  EXPECT_EQ(solver.statistics().initial_mu, capped.solution.barrier);
  ASSERT_TRUE(resumed.converged()) << resumed.solver_status;
  solver.solveOcp(p, resumed.solution, SolveRequest{200, true});
  EXPECT_EQ(solver.statistics().initial_mu,
            std::max(solver.options().warm_mu_init, resumed.solution.barrier));
  EXPECT_LT(solver.statistics().initial_mu, 10 * solver.options().warm_mu_init);
}

TEST(RiccatiSolver, NonFiniteModelIsAFailureNotACrash) {
  const Course c = bundledCourse("default");
  MultipleShootingProblem p(c, OcpOptions{});
  Params th = c.vehicle.params;
  th[kMass] = std::nan("");
  p.configure(20, 0.0, c.start.state(), th);
  PrimalDual start;
  start.z = p.pack(astarGuess(c));
  RiccatiSolver solver;
  const SolveResult r = solver.solveOcp(p, start, SolveRequest{20, false});
  EXPECT_EQ(r.status, SolveStatus::kFailure);
  EXPECT_EQ(r.solver_status, "invalid_number");
}

TEST(RiccatiSolver, SolvesAreRepeatableBitForBit) {
  const Course c = bundledCourse("flyover");
  const Trajectory g = astarGuess(c);
  RiccatiSolver s1, s2;
  const OpenLoopSolution a = solveOpenLoop(c, OcpOptions{}, g, s1, 200);
  solveOpenLoop(c, OcpOptions{}, g, s2, 3);  // a different history in the same workspace
  const OpenLoopSolution b = solveOpenLoop(c, OcpOptions{}, g, s2, 200);
  EXPECT_EQ(a.result.iterations, b.result.iterations);
  EXPECT_EQ(a.result.solution.z, b.result.solution.z);
}

// The stage-parallel loops change nothing: a cold and a warm solve with 1 and 3 threads give
// the same iterations and the same point, bit for bit.
TEST(RiccatiSolver, ThreadsChangeNoResultBitForBit) {
  const Course c = bundledCourse("narrow10");
  const Trajectory g = astarGuess(c);
  RiccatiOptions o1, o3;
  setRiccatiOption(o3, "threads=3");
  EXPECT_EQ(o3.threads, 3);
  RiccatiSolver s1(o1), s3(o3);
  const OpenLoopSolution a = solveOpenLoop(c, OcpOptions{}, g, s1, 60);
  const OpenLoopSolution b = solveOpenLoop(c, OcpOptions{}, g, s3, 60);
  EXPECT_GT(a.result.iterations, 10);
  EXPECT_EQ(a.result.iterations, b.result.iterations);
  EXPECT_EQ(a.result.solution.z, b.result.solution.z);
  EXPECT_EQ(s1.statistics().line_search_trials, s3.statistics().line_search_trials);
  // A warm solve from that point after x̂ moved.
  MultipleShootingProblem p(c, OcpOptions{});
  const int N = c.timing.totalSteps() - 1;
  State x0 = a.trajectory.x[1];
  x0[0] += 0.02;
  p.configure(N, c.timing.sample_time, x0, c.vehicle.params);
  const PrimalDual start = p.shift(a.result.solution, N + 1);
  const SolveResult wa = s1.solveOcp(p, start, SolveRequest{20, true});
  const SolveResult wb = s3.solveOcp(p, start, SolveRequest{20, true});
  EXPECT_EQ(wa.iterations, wb.iterations);
  EXPECT_EQ(wa.solution.z, wb.solution.z);
  EXPECT_EQ(wa.solution.lambda, wb.solution.lambda);
}

TEST(RiccatiSolver, OptionsAreValidatedWithTheirName) {
  RiccatiOptions o;
  setRiccatiOption(o, "tol=1e-6");
  EXPECT_EQ(o.tol, 1e-6);
  setRiccatiOption(o, "acceptable_iter=0");
  EXPECT_EQ(o.acceptable_iter, 0);
  auto message = [&](const std::string& kv) {
    try {
      setRiccatiOption(o, kv);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("toll=1").find("unknown option 'toll'"), std::string::npos);
  EXPECT_NE(message("tol=-1").find("tol=-1: must be a number > 0"), std::string::npos);
  EXPECT_NE(message("tol=abc").find("must be a number"), std::string::npos);
  EXPECT_NE(message("tol").find("expected key=value"), std::string::npos);
  EXPECT_NE(message("acceptable_iter=1.5").find("whole number"), std::string::npos);
  EXPECT_NE(message("threads=0").find("threads=0: must be a number > 0"), std::string::npos);
  EXPECT_NE(message("threads=65").find("at most 64 threads"), std::string::npos);
  setRiccatiOption(o, "slack_reset=on");
  EXPECT_EQ(o.slack_reset, Scope::kOn);
  setRiccatiOption(o, "slack_reset=off");
  EXPECT_EQ(o.slack_reset, Scope::kOff);
  setRiccatiOption(o, "slack_reset=loop");
  EXPECT_EQ(o.slack_reset, Scope::kInLoop);
  setRiccatiOption(o, "screen=on");
  EXPECT_EQ(o.screen, Scope::kOn);
  setRiccatiOption(o, "screen=off");
  EXPECT_EQ(o.screen, Scope::kOff);
  setRiccatiOption(o, "screen_radius=0.5");
  EXPECT_EQ(o.screen_radius, 0.5);
  EXPECT_NE(message("screen=1").find("screen=1: must be loop, on or off"), std::string::npos);
  EXPECT_NE(message("screen_radius=0").find("screen_radius=0: must be a number > 0"),
            std::string::npos);
  setRiccatiOption(o, "warm_max_infeasibility=0.5");
  EXPECT_EQ(o.warm_max_infeasibility, 0.5);
  EXPECT_EQ(o.constr_mult_init, Scope::kAlone);
  setRiccatiOption(o, "constr_mult_init=on");
  EXPECT_EQ(o.constr_mult_init, Scope::kOn);
  setRiccatiOption(o, "constr_mult_init=off");
  EXPECT_EQ(o.constr_mult_init, Scope::kOff);
  setRiccatiOption(o, "constr_mult_init=alone");
  EXPECT_EQ(o.constr_mult_init, Scope::kAlone);
  setRiccatiOption(o, "constr_mult_init_max=0");
  EXPECT_EQ(o.constr_mult_init_max, 0.0);
  EXPECT_NE(message("constr_mult_init=loop").find("must be alone, on or off"), std::string::npos);
  EXPECT_NE(message("constr_mult_init_max=-1").find("must be a number >= 0"), std::string::npos);
  EXPECT_EQ(o.max_soc, 0);
  setRiccatiOption(o, "max_soc=4");
  EXPECT_EQ(o.max_soc, 4);
  EXPECT_NE(message("max_soc=1.5").find("whole number"), std::string::npos);
  EXPECT_EQ(o.cold_restarts, 2);
  setRiccatiOption(o, "cold_restarts=0");
  EXPECT_EQ(o.cold_restarts, 0);
  EXPECT_NE(message("cold_restarts=-1").find("cold_restarts=-1"), std::string::npos);
  setRiccatiOption(o, "mu_strategy=probing");
  EXPECT_EQ(o.mu_strategy, MuStrategy::kProbing);
  setRiccatiOption(o, "mu_strategy=monotone");
  EXPECT_EQ(o.mu_strategy, MuStrategy::kMonotone);
  setRiccatiOption(o, "mu_strategy=loop");
  EXPECT_EQ(o.mu_strategy, MuStrategy::kInLoop);
  EXPECT_NE(message("mu_strategy=adaptive")
                .find("mu_strategy=adaptive: must be loop, probing or monotone"),
            std::string::npos);
  EXPECT_NE(message("slack_reset=yes").find("slack_reset=yes: must be loop, on or off"),
            std::string::npos);
  setRiccatiOption(o, "warm_predictor=off");
  EXPECT_FALSE(o.warm_predictor);
  setRiccatiOption(o, "predictor_radius=0.1");
  EXPECT_EQ(o.predictor_radius, 0.1);
  setRiccatiOption(o, "warm_predictor=on");
  EXPECT_TRUE(o.warm_predictor);
  EXPECT_NE(message("warm_predictor=1").find("warm_predictor=1: must be on or off"),
            std::string::npos);
}

}  // namespace
}  // namespace quadnav
