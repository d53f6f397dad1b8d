#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "quadnav/ocp/open_loop.hpp"
#include "quadnav/ocp/solution_check.hpp"
#include "quadnav/solvers/ipopt_solver.hpp"
#include "quadnav/solvers/riccati_solver.hpp"
#include "quadnav/solvers/sqp_solver.hpp"
#include "tests/bundled_courses.hpp"

namespace quadnav {
namespace {

using testing::astarGuess;
using testing::bundledCourse;

SqpOptions tight() {
  SqpOptions o;
  for (const char* kv :
       {"tol=1e-8", "constr_viol_tol=1e-8", "dual_inf_tol=1e-8", "compl_inf_tol=1e-8"})
    setSqpOption(o, kv);
  return o;
}

// The default course over its whole horizon from the start, and its cold start (the A* guess).
struct DefaultCourse {
  Course c = bundledCourse("default");
  MultipleShootingProblem p{c, OcpOptions{}};
  PrimalDual cold;
  DefaultCourse() {
    p.configure(c.timing.totalSteps(), 0.0, c.start.state(), c.vehicle.params);
    cold = PrimalDual{p.pack(astarGuess(c)), {}, {}, {}};
  }
};

class SqpCourse : public ::testing::TestWithParam<const char*> {};

// From the A* guess on every bundled course: converged, and the plan holds when re-simulated
// densely.
TEST_P(SqpCourse, ConvergesFromTheAstarGuessAndHoldsOnDenseResimulation) {
  const Course c = bundledCourse(GetParam());
  SqpSolver solver;
  const OpenLoopSolution s = solveOpenLoop(c, OcpOptions{}, astarGuess(c), solver, 200);
  ASSERT_EQ(s.result.status, SolveStatus::kSuccess) << s.result.solver_status;
  EXPECT_GT(s.result.qp_iterations, s.result.iterations);
  EXPECT_LT(s.result.max_constraint_violation, 1e-3);
  const SolutionCheck chk = checkSolution(c, s.trajectory, c.vehicle.params, 0.0);
  EXPECT_TRUE(chk.ok());
}

// Tightening the tolerances continues the path of the default ones: the objective moves by less
// than their accuracy, not to another local optimum (the QPs' tolerance follows SQP's error).
TEST_P(SqpCourse, ATighterToleranceKeepsTheDefaultsOptimum) {
  const Course c = bundledCourse(GetParam());
  const Trajectory g = astarGuess(c);
  SqpSolver loose, strict(tight());
  const OpenLoopSolution a = solveOpenLoop(c, OcpOptions{}, g, loose, 200);
  const OpenLoopSolution b = solveOpenLoop(c, OcpOptions{}, g, strict, 1000);
  ASSERT_EQ(a.result.status, SolveStatus::kSuccess) << a.result.solver_status;
  ASSERT_EQ(b.result.status, SolveStatus::kSuccess) << b.result.solver_status;
  EXPECT_NEAR(a.result.objective, b.result.objective, 1e-3 * std::abs(b.result.objective));
}

INSTANTIATE_TEST_SUITE_P(Courses, SqpCourse,
                         ::testing::Values("default", "rotated", "flyover", "narrow10", "maze"));

IpoptSolver tightIpopt() {
  IpoptSettings s = defaultIpoptSettings();
  for (const char* k : {"tol", "constr_viol_tol", "dual_inf_tol", "compl_inf_tol"})
    s.options.push_back({k, "1e-8"});
  s.options.push_back({"acceptable_iter", "0"});
  return IpoptSolver(s);
}

class SqpAsIpopt : public ::testing::TestWithParam<const char*> {};

// Where SQP and IPOPT stop in the same local optimum at tight tolerances (flyover, narrow10,
// the maze; not default and rotated, docs/ocp.md), the objectives agree.
TEST_P(SqpAsIpopt, TightTolerancesReachIpoptsObjective) {
  const Course c = bundledCourse(GetParam());
  const Trajectory g = astarGuess(c);
  SqpSolver sqp(tight());
  IpoptSolver ipopt = tightIpopt();
  const OpenLoopSolution a = solveOpenLoop(c, OcpOptions{}, g, sqp, 1000);
  const OpenLoopSolution b = solveOpenLoop(c, OcpOptions{}, g, ipopt, 1000);
  ASSERT_EQ(a.result.status, SolveStatus::kSuccess) << a.result.solver_status;
  ASSERT_TRUE(b.result.converged()) << b.result.solver_status;
  EXPECT_NEAR(a.result.objective, b.result.objective, 1e-4 * std::abs(b.result.objective));
  EXPECT_LT(a.result.max_constraint_violation, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Courses, SqpAsIpopt, ::testing::Values("flyover", "narrow10", "maze"));

// Where they do not (the default course: 4.8916 against IPOPT's 4.8604), SQP's point is a
// local optimum in its own right: IPOPT warm started there (primal and dual) stays there.
// SQP at 1e-8 from the A* guess over the whole horizon.
OpenLoopSolution tightSqpFromAstar(const Course& c) {
  SqpSolver sqp(tight());
  return solveOpenLoop(c, OcpOptions{}, astarGuess(c), sqp, 1000);
}

TEST(SqpSolver, ADifferentOptimumIsOneIpoptAcceptsToo) {
  DefaultCourse d;
  const OpenLoopSolution a = tightSqpFromAstar(d.c);
  ASSERT_EQ(a.result.status, SolveStatus::kSuccess) << a.result.solver_status;
  IpoptSolver ipopt = tightIpopt();
  const SolveResult b = ipopt.solveOcp(d.p, a.result.solution, SolveRequest{1000, true});
  ASSERT_TRUE(b.converged()) << b.solver_status;
  EXPECT_NEAR(a.result.objective, b.objective, 1e-6 * std::abs(a.result.objective));
  EXPECT_LT(b.iterations, 10);
}

// The default course's problem has several local optima within 2 % of each other, and IPOPT's
// from the A* guess is not the lowest. SQP's is a strict local minimum, not a saddle: from its
// point moved by 0.01·sin(1.7 i) in every variable SQP returns to it. Moved by 0.08–0.1 along
// sin(f i), f = 0.36–0.38, SQP warm started there converges to 4.8404 (3 of these 9 starts
// here, the others back at 4.8916: which one is chaotic in the start), below IPOPT's 4.8604,
// a point IPOPT accepts too (docs/ocp.md, "SQP at tight tolerances").
TEST(SqpSolver, TheDefaultCourseHasSeveralLocalOptima) {
  DefaultCourse d;
  const Course& c = d.c;
  const OpenLoopSolution a = tightSqpFromAstar(c);
  ASSERT_EQ(a.result.status, SolveStatus::kSuccess) << a.result.solver_status;
  auto fromMoved = [&](double by, double f) {
    PrimalDual m = a.result.solution;
    for (int i = 0; i < m.z.size(); ++i) m.z[i] += by * std::sin(f * i);
    SqpSolver s(tight());
    const SolveResult r = s.solveOcp(d.p, m, SolveRequest{1000, true});
    EXPECT_EQ(r.status, SolveStatus::kSuccess) << r.solver_status;
    return r;
  };
  EXPECT_NEAR(fromMoved(0.01, 1.7).objective, a.result.objective, 1e-6 * a.result.objective);

  SolveResult lowest = a.result;
  for (double by : {0.08, 0.09, 0.1})
    for (double f : {0.36, 0.37, 0.38})
      if (SolveResult r = fromMoved(by, f); r.objective < lowest.objective) lowest = std::move(r);
  IpoptSolver ipopt = tightIpopt();
  const OpenLoopSolution from_astar = solveOpenLoop(c, OcpOptions{}, astarGuess(c), ipopt, 1000);
  ASSERT_TRUE(from_astar.result.converged()) << from_astar.result.solver_status;
  EXPECT_LT(lowest.objective, from_astar.result.objective * (1 - 1e-3));
  EXPECT_TRUE(checkSolution(c, d.p.unpack(lowest.solution.z), c.vehicle.params, 0.0).ok());
  const SolveResult accepted = ipopt.solveOcp(d.p, lowest.solution, SolveRequest{1000, true});
  ASSERT_TRUE(accepted.converged()) << accepted.solver_status;
  EXPECT_NEAR(accepted.objective, lowest.objective, 1e-6 * lowest.objective);
  EXPECT_LT(accepted.iterations, 10);
}

// The default course due in 2.5 s (timed for full thrust): linearised at the A* guess's hover,
// its rows cannot all hold together and the first QPs have no solution. In elastic mode SQP
// converges from there, to a plan that holds when re-simulated; without it, it fails.
TEST(SqpSolver, ElasticQpsConvergeWhereTheLinearisedRowsCannotHold) {
  Course c = bundledCourse("default");
  c.timing.target_time = 2.5;
  SqpSolver solver;
  const OpenLoopSolution s = solveOpenLoop(c, OcpOptions{}, astarGuess(c), solver, 200);
  ASSERT_EQ(s.result.status, SolveStatus::kSuccess) << s.result.solver_status;
  EXPECT_GT(solver.statistics().elastic, 0);
  EXPECT_TRUE(checkSolution(c, s.trajectory, c.vehicle.params, 0.0).ok());
  SqpOptions hard;
  setSqpOption(hard, "qp_elastic=0");
  SqpSolver without(hard);
  const OpenLoopSolution f = solveOpenLoop(c, OcpOptions{}, astarGuess(c), without, 200);
  EXPECT_EQ(f.result.status, SolveStatus::kFailure);
  EXPECT_EQ(without.statistics().elastic, 0);
}

TEST(SqpSolver, GaussNewtonConvergesToTheExactHessiansPoint) {
  const Course c = bundledCourse("rotated");
  const Trajectory g = astarGuess(c);
  SqpOptions gn = tight();
  gn.hessian = HessianApproximation::kGaussNewton;
  SqpSolver exact(tight()), approx(gn);
  const OpenLoopSolution a = solveOpenLoop(c, OcpOptions{}, g, exact, 1000);
  const OpenLoopSolution b = solveOpenLoop(c, OcpOptions{}, g, approx, 1000);
  ASSERT_EQ(a.result.status, SolveStatus::kSuccess) << a.result.solver_status;
  ASSERT_EQ(b.result.status, SolveStatus::kSuccess) << b.result.solver_status;
  EXPECT_NEAR(a.result.objective, b.result.objective, 1e-6 * std::abs(a.result.objective));
}

TEST(SqpSolver, IterationCapReturnsTheLastIterate) {
  const Course c = bundledCourse("maze");
  SqpSolver solver;
  const OpenLoopSolution s = solveOpenLoop(c, OcpOptions{}, astarGuess(c), solver, 2);
  EXPECT_EQ(s.result.status, SolveStatus::kIterationCap);
  EXPECT_EQ(s.result.iterations, 2);
  EXPECT_TRUE(s.result.solution.z.allFinite());
}

TEST(SqpSolver, RepeatedSolvesAreBitIdentical) {
  const Course c = bundledCourse("narrow10");
  const Trajectory g = astarGuess(c);
  SqpSolver a, b;
  const OpenLoopSolution x = solveOpenLoop(c, OcpOptions{}, g, a, 200);
  const OpenLoopSolution y = solveOpenLoop(c, OcpOptions{}, g, b, 200);
  const OpenLoopSolution z = solveOpenLoop(c, OcpOptions{}, g, a, 200);  // reused workspaces
  EXPECT_EQ(x.result.solution.z, y.result.solution.z);
  EXPECT_EQ(x.result.solution.z, z.result.solution.z);
}

TEST(SqpSolver, OptionsAreValidatedByName) {
  SqpOptions o;
  setSqpOption(o, "qp_tol=1e-7");
  setSqpOption(o, "qp_max_iter=12");
  setSqpOption(o, "rti_feedback=qp");
  setSqpOption(o, "qp_warm_floor=0.01");
  EXPECT_EQ(o.qp_elastic_weight, 1e4);
  setSqpOption(o, "qp_elastic=0");
  EXPECT_EQ(o.qp_elastic_weight, 0.0);
  EXPECT_TRUE(o.warm_qps);
  setSqpOption(o, "warm_qp=off");
  EXPECT_FALSE(o.warm_qps);
  EXPECT_FALSE(RtiSolver(o).preparesBeforeMeasurement());
  setSqpOption(o, "rti_theta=prior");
  EXPECT_TRUE(RtiSolver(o).preparesBeforeMeasurement());
  setSqpOption(o, "rti_theta=updated");
  EXPECT_FALSE(o.rti_prior_theta);
  setSqpOption(o, "rti_warmup=off");
  EXPECT_FALSE(o.rti_warm_up);
  setSqpOption(o, "rti_warmup=on");
  EXPECT_TRUE(o.rti_warm_up);
  EXPECT_EQ(o.rti_screen, 1.0);
  setSqpOption(o, "rti_screen=0");
  EXPECT_EQ(o.rti_screen, 0.0);
  setSqpOption(o, "rti_screen=2.5");
  EXPECT_EQ(o.rti_screen, 2.5);
  EXPECT_EQ(o.rti_damping, 10.0);
  setSqpOption(o, "rti_damping=0");
  EXPECT_EQ(o.rti_damping, 0.0);
  EXPECT_EQ(o.rti_max_violation, 0.5);
  setSqpOption(o, "rti_max_violation=0");
  EXPECT_EQ(o.rti_max_violation, 0.0);
  EXPECT_EQ(o.qp_warm_step, 0.3);
  setSqpOption(o, "qp_warm_step=0");
  EXPECT_EQ(o.qp_warm_step, 0.0);
  EXPECT_EQ(o.qp_tol, 1e-7);
  EXPECT_EQ(o.qp_warm_floor, 0.01);
  EXPECT_EQ(o.qp_max_iterations, 12);
  EXPECT_EQ(o.rti_feedback, RtiFeedback::kQp);
  for (const char* bad :
       {"qp_tol", "qp_tol=", "qp_tol=-1", "qp_tol=x", "qp_max_iter=1.5", "rti_feedback=both",
        "rti_theta=new", "rti_warmup=yes", "qp_warm_floor=0", "rti_screen=-1", "rti_screen=inf",
        "qp_warm_step=-0.1", "rti_damping=-1", "qp_elastic=-1", "warm_qp=yes",
        "rti_max_violation=-0.1", "rti_max_violation=nan", "nonsense=1"})
    EXPECT_THROW(setSqpOption(o, bad), std::invalid_argument) << bad;
}

// One RTI step from a converged solution for a nearby measured state: the tangential
// predictor's input is the fully solved QP's up to second-order terms.
TEST(RtiSolver, SensitivityFeedbackAgreesWithTheFullQpToSecondOrder) {
  const Course c = bundledCourse("default");
  const Trajectory g = astarGuess(c);
  MultipleShootingProblem p(c, OcpOptions{});
  const int N = c.timing.totalSteps();
  p.configure(N, 0.0, c.start.state(), c.vehicle.params);
  RiccatiSolver full;
  SolveResult converged = full.solveOcp(p, PrimalDual{p.pack(g), {}, {}, {}}, {200, false});
  ASSERT_TRUE(converged.converged());
  State x = c.start.state();
  x[kVx] += 0.02;
  x[kPz] -= 0.01;
  p.configure(N, 0.0, x, c.vehicle.params);
  SqpOptions qp;
  qp.rti_feedback = RtiFeedback::kQp;
  RtiSolver sens, exact(qp);
  const SolveRequest warm{20, true};
  const SolveResult a = sens.solveOcp(p, converged.solution, warm);
  const SolveResult b = exact.solveOcp(p, converged.solution, warm);
  ASSERT_EQ(a.status, SolveStatus::kSuccess) << a.solver_status;
  ASSERT_EQ(b.status, SolveStatus::kSuccess) << b.solver_status;
  EXPECT_EQ(a.solver_status, "rti_step");
  EXPECT_GT(a.prepare_time_s, 0.0);
  EXPECT_LE(a.prepare_time_s, a.solve_time_s);
  const Trajectory ta = p.unpack(a.solution.z), tb = p.unpack(b.solution.z);
  const Trajectory t0 = p.unpack(converged.solution.z);
  const double moved = (tb.u[0] - t0.u[0]).cwiseAbs().maxCoeff();
  EXPECT_GT(moved, 1e-4);
  EXPECT_LT((ta.u[0] - tb.u[0]).cwiseAbs().maxCoeff(), 0.05 * moved);
  EXPECT_LT((ta.x[0] - x).cwiseAbs().maxCoeff(), 1e-12);  // the plan starts at x̂
}

// RTI's damping (rti_damping) adds L·|Δp|² to its QPs: the step from a converged plan stays 0,
// and from a plan that the measured state has moved off it is shorter in position.
TEST(RtiSolver, TheDampingShortensStepsAndKeepsAConvergedPlan) {
  DefaultCourse d;
  const Course& c = d.c;
  MultipleShootingProblem& p = d.p;
  const int N = c.timing.totalSteps();
  RiccatiOptions tight;
  for (const char* kv : {"tol=1e-8", "constr_viol_tol=1e-8", "dual_inf_tol=1e-8",
                         "compl_inf_tol=1e-8", "acceptable_iter=0"})
    setRiccatiOption(tight, kv);
  RiccatiSolver full(tight);
  const SolveResult converged = full.solveOcp(p, d.cold, {200, false});
  ASSERT_TRUE(converged.converged());
  const Trajectory t0 = p.unpack(converged.solution.z);
  // The largest |Δp| over the stages of one RTI step from the converged plan.
  auto step = [&](double damping) {
    SqpOptions o;
    o.hessian = HessianApproximation::kGaussNewton;
    o.rti_damping = damping;
    RtiSolver rti(o);
    const SolveResult r = rti.solveOcp(p, converged.solution, {20, true});
    EXPECT_EQ(r.solver_status, "rti_step");
    const Trajectory t = p.unpack(r.solution.z);
    double largest = 0.0;
    for (int k = 0; k <= N; ++k) largest = std::max(largest, (t.x[k] - t0.x[k]).head<3>().norm());
    return largest;
  };
  for (double damping : {0.0, 10.0, 100.0}) EXPECT_LT(step(damping), 1e-3) << damping;
  State x = c.start.state();
  x[kVy] += 0.3;
  p.configure(N, 0.0, x, c.vehicle.params);
  const double free = step(0.0), damped = step(10.0);
  EXPECT_GT(free, 1e-2);
  EXPECT_LT(damped, 0.8 * free) << damped << " against " << free;
}

// qp_tol unset is 1e-5 for RTI's step and 1e-6 for SQP's QPs: bit for bit those values given
// explicitly, and not the other solver's (its QPs stop at another iteration). RTI's QP is solved
// for a measured state 1 m/s off the plan: nearer, its warm start meets both tolerances at once.
TEST(QpTolerance, DefaultsToEachSolversOwn) {
  DefaultCourse d;
  const Course& c = d.c;
  MultipleShootingProblem& p = d.p;
  const PrimalDual& cold = d.cold;
  RiccatiSolver full;
  const SolveResult converged = full.solveOcp(p, cold, {200, false});
  ASSERT_TRUE(converged.converged());
  State x = c.start.state();
  x[kVx] += 1.0;
  p.configure(c.timing.totalSteps(), 0.0, x, c.vehicle.params);
  auto with = [](const char* tol) {
    SqpOptions o;
    if (tol) setSqpOption(o, std::string("qp_tol=") + tol);
    return o;
  };
  auto rtiStep = [&](const char* tol) {
    SqpOptions o = with(tol);
    o.rti_feedback = RtiFeedback::kQp;  // the QP solved for the measured state
    RtiSolver rti(o);
    return rti.solveOcp(p, converged.solution, {20, true});
  };
  const SolveResult rti = rtiStep(nullptr), rti5 = rtiStep("1e-5"), rti6 = rtiStep("1e-6");
  ASSERT_EQ(rti.solver_status, "rti_step");
  EXPECT_EQ(rti.solution.z, rti5.solution.z);
  EXPECT_EQ(rti.qp_iterations, rti5.qp_iterations);
  EXPECT_LT(rti.qp_iterations, rti6.qp_iterations);
  auto sqpSolve = [&](const char* tol) {
    SqpSolver sqp(with(tol));
    return sqp.solveOcp(p, cold, {200, false});
  };
  const SolveResult sqp = sqpSolve(nullptr), sqp6 = sqpSolve("1e-6"), sqp5 = sqpSolve("1e-5");
  ASSERT_TRUE(sqp.converged()) << sqp.solver_status;
  EXPECT_EQ(sqp.solution.z, sqp6.solution.z);
  EXPECT_EQ(sqp.qp_iterations, sqp6.qp_iterations);
  EXPECT_NE(sqp.qp_iterations, sqp5.qp_iterations);
}

// A QP that fails (here: non-finite warm-start multipliers, as a corrupted shift would give)
// is a failed solve: status kFailure, "qp_failed", the loop's fallback takes over.
TEST(RtiSolver, AFailedQpIsAFailedSolve) {
  const Course c = bundledCourse("default");
  MultipleShootingProblem p(c, OcpOptions{});
  const int N = c.timing.totalSteps();
  p.configure(N, 0.0, c.start.state(), c.vehicle.params);
  RiccatiSolver full;
  SolveResult converged =
      full.solveOcp(p, PrimalDual{p.pack(astarGuess(c)), {}, {}, {}}, {200, false});
  ASSERT_TRUE(converged.converged());
  PrimalDual poisoned = converged.solution;
  poisoned.lower_multipliers[kNw * 3 + kNx] = std::nan("");
  SqpOptions gn;
  gn.hessian = HessianApproximation::kGaussNewton;  // the multipliers reach only the QP
  RtiSolver rti(gn);
  const SolveResult r = rti.solveOcp(p, poisoned, {20, true});
  EXPECT_EQ(r.status, SolveStatus::kFailure);
  EXPECT_EQ(r.solver_status, "qp_failed");
  EXPECT_EQ(rti.statistics().qp_failures, 1);
  // The next step, from a sound start, is an RTI step again.
  EXPECT_EQ(rti.solveOcp(p, converged.solution, {20, true}).solver_status, "rti_step");
}

// The full (cold) solve is the Riccati interior point with its own options — the exact Hessian
// here — whatever Hessian the RTI steps use: bit for bit the plain Riccati solver's result.
TEST(RtiSolver, TheFullSolveUsesItsOwnOptions) {
  DefaultCourse d;
  MultipleShootingProblem& p = d.p;
  const PrimalDual& cold = d.cold;
  SqpOptions gn;
  gn.hessian = HessianApproximation::kGaussNewton;
  RiccatiOptions exact, gauss_newton;
  gauss_newton.hessian = HessianApproximation::kGaussNewton;
  RtiSolver rti(gn, exact);
  RiccatiSolver a(exact), b(gauss_newton);
  const SolveRequest request{45, false};
  const SolveResult r = rti.solveOcp(p, cold, request);
  const SolveResult ra = a.solveOcp(p, cold, request);
  const SolveResult rb = b.solveOcp(p, cold, request);
  ASSERT_NE(ra.solution.z, rb.solution.z);  // the two Hessians do give different solves
  EXPECT_EQ(r.solution.z, ra.solution.z);
  EXPECT_EQ(r.iterations, ra.iterations);
}

// reserve() only moves the allocation ahead of the first solve: a cold solve and the warm
// step after it give the same results, bit for bit, with the workspaces reserved or not.
template <class Solver>
void expectReserveChangesNothing() {
  const Course c = bundledCourse("flyover");
  MultipleShootingProblem problem(c, OcpOptions{});
  const int N = c.timing.totalSteps();
  problem.configure(N, 0.0, c.start.state(), c.vehicle.params);
  PrimalDual cold;
  cold.z = problem.pack(astarGuess(c));
  Solver plain, reserved;
  reserved.reserve(problem);
  const SolveResult a = plain.solveOcp(problem, cold, SolveRequest{45, false});
  const SolveResult b = reserved.solveOcp(problem, cold, SolveRequest{45, false});
  ASSERT_TRUE(a.solution.z.allFinite());
  EXPECT_EQ(a.solution.z, b.solution.z);
  EXPECT_EQ(a.iterations, b.iterations);
  MultipleShootingProblem next(c, OcpOptions{});
  next.configure(N - 1, c.timing.sample_time, problem.unpack(a.solution.z).x[1], c.vehicle.params);
  const PrimalDual warm = next.shift(a.solution, N);
  const SolveResult wa = plain.solveOcp(next, warm, SolveRequest{20, true});
  const SolveResult wb = reserved.solveOcp(next, warm, SolveRequest{20, true});
  EXPECT_EQ(wa.solution.z, wb.solution.z);
  EXPECT_EQ(wa.iterations, wb.iterations);
}

// The warm-up after a full solve that steps follow (a preparation at its solution, thrown away)
// is timed as that step's preparation and changes no result, bit for bit: neither the full
// solve's nor the next RTI step's. Without steps to follow, or with rti_warmup=off, none runs.
TEST(RtiSolver, TheWarmUpIsTimedAndChangesNoResult) {
  const Course c = bundledCourse("flyover");
  MultipleShootingProblem problem(c, OcpOptions{});
  const int N = c.timing.totalSteps();
  problem.configure(N, 0.0, c.start.state(), c.vehicle.params);
  const PrimalDual cold{problem.pack(astarGuess(c)), {}, {}, {}};
  SqpOptions on, off;
  setSqpOption(off, "rti_warmup=off");
  RiccatiOptions first;  // the full solve the same with steps to follow or without
  setRiccatiOption(first, "slack_reset=on");
  setRiccatiOption(first, "mu_strategy=probing");
  setRiccatiOption(first, "screen=on");
  setRiccatiOption(first, "constr_mult_init=off");
  RtiSolver warmed(on, first), unwarmed(off, first), single(on, first);
  const SolveResult a = warmed.solveOcp(problem, cold, SolveRequest{200, false, true});
  const SolveResult b = unwarmed.solveOcp(problem, cold, SolveRequest{200, false, true});
  const SolveResult s = single.solveOcp(problem, cold, SolveRequest{200, false, false});
  ASSERT_TRUE(a.converged()) << a.solver_status;
  EXPECT_EQ(a.solution.z, b.solution.z);
  EXPECT_EQ(a.solution.z, s.solution.z);
  EXPECT_GT(a.warm_up_s, 0.0);
  EXPECT_EQ(a.prepare_time_s, a.warm_up_s);
  EXPECT_LT(a.prepare_time_s, a.solve_time_s);
  EXPECT_EQ(warmed.statistics().prepare_s, a.prepare_time_s);
  EXPECT_EQ(warmed.statistics().qp_iterations, 0);  // the warm-up's QP is no step's
  for (const SolveResult& r : {b, s}) {
    EXPECT_EQ(r.prepare_time_s, 0.0);
    EXPECT_EQ(r.warm_up_s, 0.0);
  }
  MultipleShootingProblem next(c, OcpOptions{});
  State x = problem.unpack(a.solution.z).x[1];
  x[kVx] += 0.03;
  next.configure(N - 1, c.timing.sample_time, x, c.vehicle.params);
  const PrimalDual warm = next.shift(a.solution, N);
  const SolveResult wa = warmed.solveOcp(next, warm, SolveRequest{20, true, true});
  const SolveResult wb = unwarmed.solveOcp(next, warm, SolveRequest{20, true, true});
  ASSERT_EQ(wa.solver_status, "rti_step");
  EXPECT_EQ(wa.solution.z, wb.solution.z);
  EXPECT_EQ(wa.solution.lambda, wb.solution.lambda);
  EXPECT_EQ(wa.qp_iterations, wb.qp_iterations);
  EXPECT_EQ(wa.warm_up_s, 0.0);
}

TEST(Reserve, ChangesNoResultOfTheRiccatiSolver) { expectReserveChangesNothing<RiccatiSolver>(); }
TEST(Reserve, ChangesNoResultOfSqp) { expectReserveChangesNothing<SqpSolver>(); }
TEST(Reserve, ChangesNoResultOfRti) { expectReserveChangesNothing<RtiSolver>(); }

}  // namespace
}  // namespace quadnav
